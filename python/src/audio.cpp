// rigsense._audio: bindings of include/rigsense/audio/ (WAV IO, microphone arrays, GCC-PHAT,
// SRP-PHAT direction of arrival, sound side, the room simulator, keyword recognition).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>

#include "module_common.hpp"
#include "named_result.hpp"
#include "numpy_views.hpp"
#include "options_arguments.hpp"
#include "rigsense/audio/audio_clip.hpp"
#include "rigsense/audio/doa.hpp"
#include "rigsense/audio/gcc_phat.hpp"
#include "rigsense/audio/keyword_recognizer.hpp"
#include "rigsense/audio/mic_array.hpp"
#include "rigsense/audio/room_simulator.hpp"
#include "rigsense/audio/sound_side.hpp"
#include "rigsense/audio/speaker_recognizer.hpp"
#include "rigsense/audio/streaming_doa.hpp"

namespace rigsense::python {
namespace {
namespace py = pybind11;
using namespace rigsense::audio;
using Samples = py::array_t<float, py::array::c_style>;

// One SRP-PHAT plan per thread, reused while the array and options stay the same: building it
// (FFT set-up, block buffers) per call cost more than the estimate itself.
SrpPhat& cached_srp(const MicArray& array, const SrpPhatOptions& options) {
  thread_local std::unique_ptr<SrpPhat> cached;
  if (!cached || cached->options() != options || cached->array().positions_m != array.positions_m ||
      cached->array().sample_rate_hz != array.sample_rate_hz)
    cached = std::make_unique<SrpPhat>(array, options);
  return *cached;
}

/// (N, C) float32 C-contiguous view of `object` (no copy when it already is one; a 1-D array is
/// one channel). Other dtypes are converted; NaN checks happen in the kernel.
Samples samples_from(const py::object& object, const char* argument) {
  py::array array = py::array::ensure(object);
  require(bool(array), argument, "must be an array of samples");
  require(array.ndim() == 1 || array.ndim() == 2, argument, "must be (N, C) or (N,), got ", array.ndim(),
          " dimensions");
  const auto kind = array.dtype().kind();
  require(kind == 'f' || kind == 'i' || kind == 'u', argument, "must be numeric, got dtype ",
          std::string(py::str(array.dtype())));
  if (kind == 'i' && array.itemsize() == 2) {
    // int16 PCM: scale to [-1, 1] like read_wav does.
    auto asfloat = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
    auto scaled = Samples(asfloat.request().shape);
    float* out = scaled.mutable_data();
    for (py::ssize_t i = 0; i < asfloat.size(); ++i) out[i] = asfloat.data()[i] / 32768.0f;
    array = scaled;
  } else if (kind == 'i' && array.itemsize() == 4) {
    auto asdouble = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
    auto scaled = Samples(asdouble.request().shape);
    float* out = scaled.mutable_data();
    for (py::ssize_t i = 0; i < asdouble.size(); ++i) out[i] = float(asdouble.data()[i] / 2147483648.0);
    array = scaled;
  }
  // float64 (numpy's default, pyroomacoustics' signals) and other dtypes are cast to float32
  // (Samples::ensure alone refused them: "cannot be converted to float32").
  Samples samples =
      Samples::ensure(py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array));
  require(bool(samples), argument, "cannot be converted to float32");
  if (samples.ndim() == 1) samples = samples.reshape({samples.shape(0), py::ssize_t(1)});
  return samples;
}

MicArray array_from_positions(const py::object& positions, double fs, const char* argument) {
  if (py::isinstance<MicArray>(positions)) {
    MicArray array = positions.cast<MicArray>();
    return array;
  }
  auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(positions);
  require(bool(p) && p.ndim() == 2 && (p.shape(1) == 3 || p.shape(1) == 2 || p.shape(1) == 1), argument,
          "must be a MicArray or a (C, 3) array of positions in metres");
  MicArray array;
  array.name = "user";
  array.sample_rate_hz = fs;
  for (py::ssize_t i = 0; i < p.shape(0); ++i) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (py::ssize_t k = 0; k < p.shape(1); ++k) v[k] = p.at(i, k);
    array.positions_m.push_back(v);
  }
  try {
    array.check();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(argument) + ": " + e.what());
  }
  return array;
}

py::array_t<float> clip_to_numpy(AudioClip clip) {
  auto* owner = new std::vector<float>(std::move(clip.samples));
  py::capsule free_when_done(owner, [](void* v) { delete static_cast<std::vector<float>*>(v); });
  return py::array_t<float>({py::ssize_t(owner->size() / size_t(clip.channels)), py::ssize_t(clip.channels)},
                            owner->data(), free_when_done);
}

/// A multichannel block as (N, C) float32 from either layout. `axis` is the time axis: None or 0
/// for (N, C), samples x channels (read_wav's, the default); 1 or -1 for (C, N), channels x
/// samples (pyroomacoustics' room.mic_array.signals). Without `axis`, a 2-D array with more
/// channels than samples whose channel count is not the array's is refused as transposed.
Samples multichannel_from(const py::object& object, const std::optional<int>& axis, int microphones,
                          const char* argument) {
  require(!axis || *axis == 0 || *axis == 1 || *axis == -1, "axis",
          "must be 0 ((N, C): samples x channels) or 1 / -1 ((C, N): channels x samples), got ", *axis);
  const py::array raw = py::array::ensure(object);
  if (axis && *axis != 0 && raw && raw.ndim() == 2) return samples_from(raw.attr("T"), argument);
  const Samples s = samples_from(object, argument);
  if (!axis && raw && raw.ndim() == 2 && s.shape(1) > s.shape(0) && s.shape(1) != microphones) {
    throw InvalidArgument(std::string(argument) + ": has shape (" + std::to_string(s.shape(0)) + ", " +
                          std::to_string(s.shape(1)) + "), more channels than samples: it looks like " +
                          "channels x samples (C, N), pyroomacoustics' layout; pass axis=1 for that (the " +
                          "default is (N, C), one column per microphone, " + std::to_string(microphones) +
                          " here)");
  }
  return s;
}

/// Why an estimate has no direction, from its status (empty on success).
std::string doa_message(const DoaEstimate& e) {
  if (e.success) return "";
  switch (e.status) {
    case DoaStatus::too_short:
      return "too short: the block is shorter than one frame (frame_length)";
    case DoaStatus::too_quiet:
      return "too quiet: no frame above min_rms_dbfs";
    case DoaStatus::clipped:
      return "clipped: too many samples at full scale";
    case DoaStatus::ok:
      break;
  }
  return "no direction: the steered response has no peak";
}

/// One mono utterance as float32 (N,) from any (N,) or (N, 1) array.
std::vector<float> mono_from(const py::object& object, const char* argument) {
  const Samples s = samples_from(object, argument);
  require(s.shape(1) == 1, argument, "must be mono, got ", s.shape(1), " channels");
  return std::vector<float>(s.data(), s.data() + s.shape(0));
}

void register_speaker(py::module_& m) {
  py::class_<MfccOptions>(m, "MfccOptions", "MFCC settings (docs/audio.md): HTK mel scale, Hamming, DCT-II.")
      .def(py::init(&options_from_kwargs<MfccOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("sample_rate_hz", &MfccOptions::sample_rate_hz)
      .def_readwrite("frame_s", &MfccOptions::frame_s)
      .def_readwrite("hop_s", &MfccOptions::hop_s)
      .def_readwrite("fft_size", &MfccOptions::fft_size)
      .def_readwrite("mel_bands", &MfccOptions::mel_bands)
      .def_readwrite("coefficients", &MfccOptions::coefficients)
      .def_readwrite("low_hz", &MfccOptions::low_hz)
      .def_readwrite("high_hz", &MfccOptions::high_hz)
      .def_readwrite("pre_emphasis", &MfccOptions::pre_emphasis)
      .def("check", [](const MfccOptions& o) { o.check("options"); });
  m.def(
      "mfcc",
      [](const py::object& samples, const MfccOptions& options) {
        const std::vector<float> x = mono_from(samples, "samples");
        cv::Mat c;
        {
          py::gil_scoped_release release;
          c = mfcc(x.data(), x.size(), options);
        }
        if (c.empty())
          return py::array_t<double>(std::vector<py::ssize_t>{0, py::ssize_t(options.coefficients)});
        return to_numpy<double>(std::move(c));
      },
      py::arg("samples"), py::arg("options") = MfccOptions{},
      "(frames, coefficients) float64 MFCCs of mono samples at options.sample_rate_hz.");
  m.def(
      "mel_filter_bank",
      [](const MfccOptions& options) { return to_numpy<double>(mel_filter_bank(options)); },
      py::arg("options") = MfccOptions{}, "The (mel_bands, fft_size/2 + 1) triangular filters.");

  py::class_<SpeakerRecognition>(m, "SpeakerRecognition",
                                 "Who spoke one utterance (SpeakerRecognizer.recognize).")
      .def_readonly("success", &SpeakerRecognition::success)
      .def_readonly("label", &SpeakerRecognition::label)
      .def_readonly("probability", &SpeakerRecognition::probability)
      .def_readonly("mean_log_likelihood", &SpeakerRecognition::mean_log_likelihood)
      .def_readonly("voiced_frames", &SpeakerRecognition::voiced_frames)
      .def_readonly("log_likelihoods", &SpeakerRecognition::log_likelihoods)
      .def("__repr__", [](const SpeakerRecognition& r) {
        return r.success ? "SpeakerRecognition(label=" + std::to_string(r.label) +
                               ", probability=" + std::to_string(r.probability) + ")"
                         : std::string("SpeakerRecognition(success=False)");
      });
  py::class_<SpeakerRecognizer>(m, "SpeakerRecognizer", R"doc(
Who is speaking: one diagonal Gaussian mixture per speaker over MFCC frames (Reynolds & Rose 1995).

SpeakerRecognizer(components=16, voiced_range_db=30.0, min_rms_dbfs=-50.0, min_voiced_frames=20,
                  seed=0, mfcc=MfccOptions())
fit(utterances, labels, fs): utterances are mono float arrays (any length), labels ints.
recognize(samples, fs) -> SpeakerRecognition; save(path); SpeakerRecognizer.load(path).
)doc")
      .def(py::init([](int components, double voiced_range_db, double min_rms_dbfs, int min_voiced_frames,
                       int seed, const MfccOptions& mfcc_options) {
             SpeakerRecognizerOptions o;
             o.components = components;
             o.voiced_range_db = voiced_range_db;
             o.min_rms_dbfs = min_rms_dbfs;
             o.min_voiced_frames = min_voiced_frames;
             o.seed = seed;
             o.mfcc = mfcc_options;
             return SpeakerRecognizer(o);
           }),
           py::arg("components") = 16, py::arg("voiced_range_db") = 30.0, py::arg("min_rms_dbfs") = -50.0,
           py::arg("min_voiced_frames") = 20, py::arg("seed") = 0, py::arg("mfcc") = MfccOptions{})
      .def(
          "fit",
          [](SpeakerRecognizer& self, const py::list& utterances, const std::vector<int>& labels, double fs) {
            std::vector<std::vector<float>> u;
            for (std::size_t i = 0; i < utterances.size(); ++i)
              u.push_back(mono_from(utterances[i], ("utterances[" + std::to_string(i) + "]").c_str()));
            py::gil_scoped_release release;
            self.train(u, labels, fs);
          },
          py::arg("utterances"), py::arg("labels"), py::arg("fs"))
      .def(
          "recognize",
          [](const SpeakerRecognizer& self, const py::object& samples, double fs) {
            const std::vector<float> x = mono_from(samples, "samples");
            py::gil_scoped_release release;
            return self.recognize(x.data(), x.size(), fs);
          },
          py::arg("samples"), py::arg("fs"))
      .def("save", &SpeakerRecognizer::save, py::arg("path"))
      .def_static("load", &SpeakerRecognizer::load, py::arg("path"))
      .def_property_readonly("classes_", &SpeakerRecognizer::classes)
      .def_property_readonly("fitted", &SpeakerRecognizer::trained);
}

void register_audio(py::module_ m) {
  py::class_<MicArray>(m, "MicArray", R"doc(
A microphone array as data: positions (C, 3) in metres in the array frame (+x = the user's right
facing the sensor, +y up, +z out of the sensor), channel order = row order, and the sample rate.
Azimuth is measured in the x-z plane from +z, positive towards +x.)doc")
      .def(py::init([](const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& positions_m,
                       double sample_rate_hz, const std::string& name) {
             MicArray array;
             array.name = name;
             array.sample_rate_hz = sample_rate_hz;
             for (Eigen::Index i = 0; i < positions_m.rows(); ++i)
               array.positions_m.push_back(positions_m.row(i));
             array.check("positions_m");
             return array;
           }),
           py::arg("positions_m"), py::arg("sample_rate_hz") = 16000.0, py::arg("name") = "user")
      .def_static(
          "kinect_v1", &MicArray::kinect_v1,
          "The Kinect v1 array: libfreenect mics 1..4 at x = -0.113, +0.036, +0.076, +0.113 m, 16 kHz.")
      .def_readonly("name", &MicArray::name)
      .def_readonly("sample_rate_hz", &MicArray::sample_rate_hz)
      .def_property_readonly("positions_m",
                             [](const MicArray& a) {
                               Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> out(a.channels(), 3);
                               for (int i = 0; i < a.channels(); ++i) out.row(i) = a.positions_m[size_t(i)];
                               return out;
                             })
      .def_property_readonly("channels", &MicArray::channels)
      .def_property_readonly("aperture_m", &MicArray::aperture_m)
      .def("__repr__", [](const MicArray& a) {
        return "MicArray('" + a.name + "', " + std::to_string(a.channels()) + " mics, " +
               std::to_string(int(a.sample_rate_hz)) + " Hz)";
      });

  m.def(
      "read_wav",
      [](const std::string& path, bool allow_truncated) {
        AudioClip clip = [&] {
          py::gil_scoped_release release;
          return read_wav(path, allow_truncated);
        }();
        const double fs = clip.sample_rate_hz;
        const std::string truncation = clip.truncation;
        return py::make_tuple(clip_to_numpy(std::move(clip)), fs, truncation);
      },
      py::arg("path"), py::arg("allow_truncated") = false, R"doc(
Read a WAV file (PCM int16/int24/int32 or float32) as ``(samples, sample_rate_hz, truncation)``,
samples an (N, C) float32 array in [-1, 1], truncation empty unless ``allow_truncated`` read a
file cut off before the end of its data chunk. Raises rigsense.FileError for a missing, malformed
or (without ``allow_truncated``) truncated file.)doc");

  m.def(
      "write_wav",
      [](const std::string& path, const py::object& samples, double sample_rate_hz,
         const std::string& format) {
        Samples s = samples_from(samples, "samples");
        WavSampleFormat f;
        if (format == "int16")
          f = WavSampleFormat::int16;
        else if (format == "int32")
          f = WavSampleFormat::int32;
        else if (format == "float32")
          f = WavSampleFormat::float32;
        else
          throw InvalidArgument("format: must be 'int16', 'int32' or 'float32', got '" + format + "'");
        AudioClip clip;
        clip.channels = int(s.shape(1));
        clip.sample_rate_hz = sample_rate_hz;
        clip.samples.assign(s.data(), s.data() + s.size());
        py::gil_scoped_release release;
        write_wav(path, clip, f);
      },
      py::arg("path"), py::arg("samples"), py::arg("sample_rate_hz"), py::arg("format") = "int16",
      "Write (N, C) samples in [-1, 1] as a WAV file ('int16', 'int32' or 'float32').");

  py::enum_<DoaStatus>(m, "DoaStatus")
      .value("ok", DoaStatus::ok)
      .value("too_short", DoaStatus::too_short)
      .value("too_quiet", DoaStatus::too_quiet)
      .value("clipped", DoaStatus::clipped);

  py::class_<DoaEstimate> estimate(m, "DoaEstimate", R"doc(
One direction-of-arrival estimate (estimate_doa, estimate_doa_full, StreamingDoa).

``success`` False (see ``status`` and ``message``) is an expected miss: a block too short, too
quiet or clipped; ``azimuth_deg`` is then NaN and ``confidence`` 0. It unpacks as the tuple
estimate_doa returned before issue 29, ``azimuth_deg, confidence = estimate_doa(...)`` (NaN and
0.0 on a miss; also ``[0]``, ``len() == 2`` and ``==`` with that tuple).
)doc");
  estimate.def_readonly("success", &DoaEstimate::success)
      .def_readonly("status", &DoaEstimate::status)
      .def_readonly("azimuth_deg", &DoaEstimate::azimuth_deg)
      .def_readonly("azimuth_rad", &DoaEstimate::azimuth_rad)
      .def_readonly("confidence", &DoaEstimate::confidence)
      .def_readonly("coherence", &DoaEstimate::coherence)
      .def_readonly("rms_dbfs", &DoaEstimate::rms_dbfs)
      .def_readonly("clipped_fraction", &DoaEstimate::clipped_fraction)
      .def_readonly("frames_used", &DoaEstimate::frames_used)
      .def_readonly("time_s", &DoaEstimate::time_s)
      .def(py::pickle(
          [](const DoaEstimate& e) {
            return py::make_tuple(e.success, int(e.status), e.azimuth_rad, e.azimuth_deg, e.confidence,
                                  e.coherence, e.rms_dbfs, e.clipped_fraction, e.frames_used, e.time_s);
          },
          [](const py::tuple& state) {
            require(state.size() == 10, "DoaEstimate", "pickled state must have 10 fields, got ",
                    state.size());
            const int status = state[1].cast<int>();
            require(status >= 0 && status <= int(DoaStatus::clipped), "DoaEstimate", "pickled status ",
                    status, " is not a DoaStatus");
            DoaEstimate e;
            e.success = state[0].cast<bool>();
            e.status = DoaStatus(status);
            e.azimuth_rad = state[2].cast<double>();
            e.azimuth_deg = state[3].cast<double>();
            e.confidence = state[4].cast<double>();
            e.coherence = state[5].cast<double>();
            e.rms_dbfs = state[6].cast<double>();
            e.clipped_fraction = state[7].cast<double>();
            e.frames_used = state[8].cast<int>();
            e.time_s = state[9].cast<double>();
            return e;
          }))
      .def_property_readonly("message", &doa_message, "why success is False (empty on success)")
      .def("__bool__", [](const DoaEstimate& e) { return e.success; })
      .def("__repr__", [](const DoaEstimate& e) {
        return std::string("DoaEstimate(success=") + (e.success ? "True" : "False") +
               ", status=" + to_string(e.status) + ", azimuth_deg=" + std::to_string(e.azimuth_deg) +
               ", confidence=" + std::to_string(e.confidence) + ")";
      });
  add_tuple_protocol(estimate, [](const DoaEstimate& e) {
    return e.success ? py::make_tuple(e.azimuth_deg, e.confidence)
                     : py::make_tuple(std::numeric_limits<double>::quiet_NaN(), 0.0);
  });

  // estimate_doa's settings, flat: the C++ DoaOptions nests the SRP-PHAT ones in .srp.
  py::class_<DoaOptions> doa_options(m, "DoaOptions", R"doc(
estimate_doa / estimate_doa_full settings (docs/audio.md), every field by name:
DoaOptions(frame_length=512, onset_ratio=6.0, ...); ValueError for any other name.)doc");
  doa_options
      .def(py::init(&options_from_kwargs<DoaOptions>),
           "Keyword arguments set the fields by name (ValueError for any other).")
      .def_readwrite("min_rms_dbfs", &DoaOptions::min_rms_dbfs, "energy gate per frame, dBFS")
      .def_readwrite("clip_level", &DoaOptions::clip_level, "|sample| at or above this counts as clipped")
      .def_readwrite("max_clipped_fraction", &DoaOptions::max_clipped_fraction,
                     "more clipped samples than this: success False")
      .def("check", [](const DoaOptions& o) { o.check("options"); });
  const auto srp_field = [&doa_options](const char* name, auto SrpPhatOptions::*field, const char* doc) {
    doa_options.def_property(
        name, [field](const DoaOptions& o) { return o.srp.*field; },
        [field](DoaOptions& o, decltype(SrpPhatOptions{}.*field) v) { o.srp.*field = v; }, doc);
  };
  srp_field("frame_length", &SrpPhatOptions::frame_length, "samples per FFT frame");
  srp_field("hop_length", &SrpPhatOptions::hop_length, "samples between frames of a block");
  srp_field("min_frequency_hz", &SrpPhatOptions::min_frequency_hz, "lowest frequency used");
  srp_field("max_frequency_hz", &SrpPhatOptions::max_frequency_hz, "highest frequency used");
  srp_field("speed_of_sound_m_per_s", &SrpPhatOptions::speed_of_sound_m_per_s, "c");
  srp_field("azimuth_min_deg", &SrpPhatOptions::azimuth_min_deg, "search range, degrees");
  srp_field("azimuth_max_deg", &SrpPhatOptions::azimuth_max_deg, "search range, degrees");
  srp_field("coarse_step_deg", &SrpPhatOptions::coarse_step_deg, "the coarse grid's step");
  srp_field("refined_peaks", &SrpPhatOptions::refined_peaks, "local maxima refined by Newton");
  srp_field("onset_ratio", &SrpPhatOptions::onset_ratio, "direct-path weighting threshold; 0: off");
  srp_field("onset_memory", &SrpPhatOptions::onset_memory, "weight of the past in the power average");
  srp_field("min_onset_bins", &SrpPhatOptions::min_onset_bins, "fewer onset bins: all bins");
  srp_field("noise_floor_percentile", &SrpPhatOptions::noise_floor_percentile,
            "noise-aware weighting's floor percentile; 0: off");
  srp_field("noisy_onset_ratio", &SrpPhatOptions::noisy_onset_ratio, "onset threshold over the noise floor");
  srp_field("noise_limited_snr_db", &SrpPhatOptions::noise_limited_snr_db,
            "a block under this is noise-limited");
  srp_field("coherence_memory", &SrpPhatOptions::coherence_memory, "coherence weighting's memory; 0: off");
  srp_field("source_distance_m", &SrpPhatOptions::source_distance_m, "0: far field, else spherical waves");

  m.def(
      "estimate_doa_full",
      [](const py::object& samples, double fs, const py::object& mic_positions, const py::object& options,
         const std::optional<int>& axis, const py::kwargs& fields) {
        require(std::isfinite(fs) && fs > 0, "fs", "must be a positive sample rate, got ", fs);
        DoaOptions o = options_from<DoaOptions>(options, "options");
        set_options(py::cast(&o, py::return_value_policy::reference), fields);
        o.check("options");
        MicArray array = array_from_positions(mic_positions, fs, "mic_positions");
        const Samples s = multichannel_from(samples, axis, array.channels(), "samples");
        py::gil_scoped_release release;
        return estimate_doa(cached_srp(array, o.srp), s.data(), size_t(s.shape(0)), int(s.shape(1)), fs, o);
      },
      py::arg("samples"), py::arg("fs"), py::arg("mic_positions"), py::arg("options") = py::none(),
      py::arg("axis") = py::none(),
      "SRP-PHAT with direct-path and noise-aware weighting on one block; returns a DoaEstimate "
      "(see rigsense.audio.estimate_doa). options: None, a DoaOptions or a dict of its fields; "
      "keyword arguments set fields on top (noise_floor_percentile=0 turns the noise-aware "
      "weighting off, coherence_memory=0 its coherent-to-diffuse ratio weighting). axis: the time "
      "axis of samples, None or 0 for (N, C) samples x channels, 1 or -1 for (C, N) channels x "
      "samples (pyroomacoustics' room.mic_array.signals).");

  py::class_<StreamingDoa>(m, "StreamingDoa", R"doc(
Live direction of arrival: push (N, C) buffers of any length, get a list of DoaEstimate, one per
``frames_per_estimate`` frames of ``hop_length`` samples (1: per frame). The cross-spectra fade
with time constant ``history_s`` (0: each estimate stands alone).)doc")
      .def(py::init([](const MicArray& array, int frames_per_estimate, int frame_length, int hop_length,
                       double onset_ratio, double min_rms_dbfs, double history_s,
                       double noise_floor_percentile) {
             DoaOptions o;  // what StreamingDoa does not expose keeps the library's default
             o.srp.frame_length = frame_length;
             o.srp.hop_length = hop_length;
             o.srp.onset_ratio = onset_ratio;
             o.srp.noise_floor_percentile = noise_floor_percentile;
             o.min_rms_dbfs = min_rms_dbfs;
             o.check("options");
             return StreamingDoa(array, o, frames_per_estimate, history_s);
           }),
           py::arg("array"), py::arg("frames_per_estimate") = 1, py::arg("frame_length") = 512,
           py::arg("hop_length") = 128, py::arg("onset_ratio") = 6.0, py::arg("min_rms_dbfs") = -60.0,
           py::arg("history_s") = 0.1, py::arg("noise_floor_percentile") = 20.0)
      .def(
          "push",
          [](StreamingDoa& self, const py::object& samples, const std::optional<int>& axis) {
            // A live buffer may be shorter than the array is wide, so no transposition guess
            // here; axis=1 takes channels x samples.
            const Samples s =
                axis ? multichannel_from(samples, axis, -1, "samples") : samples_from(samples, "samples");
            py::gil_scoped_release release;
            return self.push(s.data(), size_t(s.shape(0)));
          },
          py::arg("samples"), py::arg("axis") = py::none(),
          "Push (N, C) samples (or (C, N) with axis=1); the estimates completed by them.")
      .def("reset", &StreamingDoa::reset);

  py::class_<DoaSmoother>(m, "DoaSmoother",
                          "Confidence-weighted exponential smoothing of DoaEstimate over time.")
      .def(py::init<double>(), py::arg("time_constant_s") = 1.0)
      .def("update", &DoaSmoother::update, py::arg("estimate"), py::arg("time_s"))
      .def("reset", &DoaSmoother::reset);

  m.def(
      "gcc_phat",
      [](const py::object& x_i, const py::object& x_j, double fs, int interpolation, bool parabolic_peak,
         double max_delay_s, double min_frequency_hz, double max_frequency_hz) {
        const Samples a = samples_from(x_i, "x_i"), b = samples_from(x_j, "x_j");
        require(a.shape(1) == 1 && b.shape(1) == 1, "x_i", "x_i and x_j must be 1-D");
        require(a.shape(0) == b.shape(0), "x_j", "must have the length of x_i (", a.shape(0), "), got ",
                b.shape(0));
        GccPhatOptions o;
        o.interpolation = interpolation;
        o.parabolic_peak = parabolic_peak;
        o.max_delay_s = max_delay_s;
        o.min_frequency_hz = min_frequency_hz;
        o.max_frequency_hz = max_frequency_hz;
        o.check("options");
        const GccPhatResult r = gcc_phat(a.data(), b.data(), int(a.shape(0)), fs, o);
        return py::make_tuple(r.success ? r.delay_s : std::nan(""), r.peak);
      },
      py::arg("x_i"), py::arg("x_j"), py::arg("fs"), py::arg("interpolation") = 4,
      py::arg("parabolic_peak") = true, py::arg("max_delay_s") = 0.0, py::arg("min_frequency_hz") = 200.0,
      py::arg("max_frequency_hz") = 7000.0,
      "GCC-PHAT delay t_i - t_j in seconds (positive when the sound reaches x_i later) and the normalised "
      "peak.");

  py::enum_<SoundSide>(m, "SoundSide")
      .value("left", SoundSide::left)
      .value("middle", SoundSide::middle)
      .value("right", SoundSide::right);
  m.def(
      "sound_side",
      [](double azimuth_deg, double band_deg, bool positive_azimuth_is_right) {
        return std::string(to_string(classify_sound_side(azimuth_deg, band_deg, positive_azimuth_is_right)));
      },
      py::arg("azimuth_deg"), py::arg("band_deg") = 5.0, py::arg("positive_azimuth_is_right") = true,
      "'left' (< -band), 'middle' ([-band, band]) or 'right' (> band); positive azimuth = the user's right "
      "by default.");

  py::class_<SoundSideTracker>(m, "SoundSideTracker",
                               "Sound side with hysteresis around the +-band boundaries.")
      .def(py::init([](double band_deg, double hysteresis_deg, bool positive_azimuth_is_right) {
             return SoundSideTracker(SoundSideOptions{band_deg, hysteresis_deg, positive_azimuth_is_right});
           }),
           py::arg("band_deg") = 5.0, py::arg("hysteresis_deg") = 1.0,
           py::arg("positive_azimuth_is_right") = true)
      .def(
          "update", [](SoundSideTracker& t, double az) { return std::string(to_string(t.update(az))); },
          py::arg("azimuth_deg"))
      .def("reset", &SoundSideTracker::reset);

  m.def(
      "simulate_room",
      [](const py::object& dry, const MicArray& array, double azimuth_deg, double distance_m, double rt60_s,
         double snr_db, int max_order, unsigned seed) {
        const Samples d = samples_from(dry, "dry");
        require(d.shape(1) == 1, "dry", "must be mono (N,), got ", d.shape(1), " channels");
        RoomOptions room;
        room.rt60_s = rt60_s;
        room.snr_db = snr_db;
        room.max_order = max_order;
        room.seed = seed;
        const std::vector<float> signal(d.data(), d.data() + d.size());
        AudioClip clip = [&] {
          py::gil_scoped_release release;
          return simulate_room(signal, array, azimuth_deg, distance_m, room);
        }();
        return clip_to_numpy(std::move(clip));
      },
      py::arg("dry"), py::arg("array"), py::arg("azimuth_deg"), py::arg("distance_m") = 1.5,
      py::arg("rt60_s") = 0.3, py::arg("snr_db") = 20.0, py::arg("max_order") = 3, py::arg("seed") = 1,
      "Shoebox image-source room (6 x 5 x 3 m, fractional delays, diffuse tail, white noise; seeded): (N, C) "
      "float32.");

  py::class_<KeywordHit>(m, "KeywordHit", "A recognised dictionary phrase with its id, times and score.")
      .def_readonly("phrase", &KeywordHit::phrase)
      .def_readonly("id", &KeywordHit::id)
      .def_readonly("start_s", &KeywordHit::start_s)
      .def_readonly("end_s", &KeywordHit::end_s)
      .def_readonly("score", &KeywordHit::score)
      .def("__repr__", [](const KeywordHit& h) {
        return "KeywordHit('" + h.phrase + "', id='" + h.id + "', " + std::to_string(h.start_s) + "-" +
               std::to_string(h.end_s) + " s)";
      });

  py::class_<KeywordPhrase>(m, "KeywordPhrase", "One dictionary entry: id (speech_ID), phrase, threshold.")
      .def_readonly("id", &KeywordPhrase::id)
      .def_readonly("phrase", &KeywordPhrase::phrase)
      .def_readonly("threshold", &KeywordPhrase::threshold);
  m.def("keyword_recognition_available", &keyword_recognition_available,
        "True when rigsense was built with pocketsphinx.");
  py::class_<KeywordRecognizer>(m, "KeywordRecognizerCore")
      .def(py::init([](const std::string& dictionary_path, const std::string& model_dir, double threshold) {
             KeywordRecognizerOptions o;
             if (!model_dir.empty()) o.model_dir = model_dir;
             o.default_threshold = threshold;
             py::gil_scoped_release release;
             return std::make_unique<KeywordRecognizer>(dictionary_path, o);
           }),
           py::arg("dictionary_path"), py::arg("model_dir") = "", py::arg("threshold") = 1e-10)
      .def(
          "recognize",
          [](KeywordRecognizer& self, const py::object& samples, double fs) {
            const Samples s = samples_from(samples, "samples");
            require(s.shape(1) == 1, "samples", "must be mono, got ", s.shape(1), " channels");
            py::gil_scoped_release release;
            return self.recognize(s.data(), size_t(s.shape(0)), fs);
          },
          py::arg("samples"), py::arg("fs"))
      .def_property_readonly("phrases", &KeywordRecognizer::phrases)
      .def_property_readonly("mode", &KeywordRecognizer::mode);
  register_speaker(m);
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_audio, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.audio compiled kernels (use rigsense.audio)";
  rigsense::python::register_audio(m);
}
