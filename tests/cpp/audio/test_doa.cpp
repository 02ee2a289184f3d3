// DOA on the kinect_sim set (0.5 s blocks, per-condition RMSE goals) and on the project's own
// room simulator at angles near the +-5 deg band under reverberation.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <vector>

#include "data_path.hpp"
#include "rigsense/audio/audio_clip.hpp"
#include "rigsense/audio/doa.hpp"
#include "rigsense/audio/room_simulator.hpp"
#include "rigsense/audio/sound_side.hpp"
#include "rigsense/audio/streaming_doa.hpp"
#include "test_support_audio.hpp"

namespace rigsense::audio {
namespace {

// The blocks of the reference evaluation: non-overlapping 0.5 s blocks whose energy is at least
// 0.1 of the file's mean (../shared/reference/audio_sim/sim_kinect_doa.py, on the recording).
std::vector<DoaEstimate> block_estimates(SrpPhat& srp, const AudioClip& clip, const DoaOptions& options) {
  const size_t block = size_t(0.5 * clip.sample_rate_hz), frames = clip.frames();
  double file_energy = 0;
  for (float v : clip.samples) file_energy += double(v) * v;
  file_energy /= double(clip.samples.size());
  std::vector<DoaEstimate> out;
  for (size_t start = 0; start + block < frames; start += block) {
    const float* data = clip.samples.data() + start * size_t(clip.channels);
    double energy = 0;
    for (size_t i = 0; i < block * size_t(clip.channels); ++i) energy += double(data[i]) * data[i];
    if (energy / double(block * size_t(clip.channels)) < 0.1 * file_energy) continue;
    out.push_back(estimate_doa(srp, data, block, clip.channels, clip.sample_rate_hz, options));
  }
  return out;
}

TEST(KinectSim, BlockRmseMeetsGoalsAndSidesAreRight) {
  RIGSENSE_REQUIRE_DATA(folder, "audio/kinect_sim");
  const auto rows = testing::read_ground_truth(folder / "ground_truth.csv");
  ASSERT_EQ(rows.size(), 39u);
  const MicArray array = MicArray::kinect_v1();
  const DoaOptions options;
  SrpPhat srp(array, options.srp);
  std::map<double, std::vector<double>> errors, confidences;
  int side_checked = 0, side_right = 0;
  for (const auto& row : rows) {
    // The default run reads two thirds of the files (every angle at RT60 0 and 0.3, a subset at
    // 0.6); scripts/eval-audio reads them all.
    if (row.rt60_s > 0.5 && std::abs(row.azimuth_deg) < 10) continue;
    const AudioClip clip = read_wav((folder / row.file).string());
    for (const DoaEstimate& e : block_estimates(srp, clip, options)) {
      ASSERT_TRUE(e.success) << row.file;
      errors[row.rt60_s].push_back(e.azimuth_deg - row.azimuth_deg);
      confidences[row.rt60_s].push_back(e.confidence);
      if (std::abs(row.azimuth_deg) >= 7) {
        ++side_checked;
        side_right += classify_sound_side(e.azimuth_deg) == classify_sound_side(row.azimuth_deg);
      }
    }
  }
  std::map<double, double> rmse, mean_confidence;
  for (auto& [rt60, e] : errors) {
    double sum = 0, c = 0;
    for (double v : e) sum += v * v;
    for (double v : confidences[rt60]) c += v;
    rmse[rt60] = std::sqrt(sum / double(e.size()));
    mean_confidence[rt60] = c / double(e.size());
    std::printf("RT60 %.1f s: %zu blocks, RMSE %.3f deg, mean confidence %.3f\n", rt60, e.size(), rmse[rt60],
                mean_confidence[rt60]);
  }
  // Goal: RMSE <= 1 deg at RT60 <= 0.3 s (the numpy SRP-PHAT gets 0.30 / 1.34 deg on these blocks).
  EXPECT_LE(rmse[0.0], 1.0);
  EXPECT_LE(rmse[0.3], 1.0);
  EXPECT_GE(double(side_right) / side_checked, 0.99) << side_right << " / " << side_checked;
  // Confidence falls as the room gets more reverberant.
  EXPECT_GT(mean_confidence[0.0], mean_confidence[0.3]);
  EXPECT_GT(mean_confidence[0.3], mean_confidence[0.6]);
}

}  // namespace
}  // namespace rigsense::audio

namespace rigsense::audio {
namespace {

AudioClip simulated(double azimuth_deg, double rt60_s, double snr_db, unsigned seed,
                    double duration_s = 1.5) {
  RoomOptions room;
  room.rt60_s = rt60_s;
  room.snr_db = snr_db;
  room.seed = seed;
  return simulate_room(testing::syllable_bursts(duration_s, 16000, seed), MicArray::kinect_v1(), azimuth_deg,
                       1.5, room);
}

TEST(SimulatedRoom, AnglesNearTheMiddleBandUnderReverberation) {
  // +-7 and +-10 deg at RT60 0.3 s: reverberation pulls a linear array towards 0 deg; the
  // direct-path weighting must keep every 0.5 s block on the right side.
  const MicArray array = MicArray::kinect_v1();
  SrpPhat srp(array);
  double sum2 = 0;
  int blocks = 0;
  for (double azimuth : {-10.0, -7.0, 7.0, 10.0}) {
    const AudioClip clip = simulated(azimuth, 0.3, 20, 11);
    for (size_t start = 0; start + 8000 <= clip.frames(); start += 8000) {
      const DoaEstimate e = estimate_doa(srp, clip.samples.data() + start * 4, 8000, 4, 16000, DoaOptions{});
      ASSERT_TRUE(e.success);
      EXPECT_EQ(classify_sound_side(e.azimuth_deg), classify_sound_side(azimuth))
          << azimuth << " -> " << e.azimuth_deg;
      sum2 += (e.azimuth_deg - azimuth) * (e.azimuth_deg - azimuth);
      ++blocks;
    }
  }
  EXPECT_LE(std::sqrt(sum2 / blocks), 1.5);
}

TEST(SimulatedRoom, AnechoicEstimatesAreWithinAFewHundredthsWithTheNearFieldModel) {
  const MicArray array = MicArray::kinect_v1();
  DoaOptions near_field;
  near_field.srp.source_distance_m = 1.5;
  for (double azimuth : {-60.0, -3.0, 0.0, 4.0, 45.0}) {
    const AudioClip clip = simulated(azimuth, 0.0, 40, 5, 0.5);
    const DoaEstimate far = estimate_doa(clip.samples.data(), clip.frames(), 4, 16000, array);
    const DoaEstimate near = estimate_doa(clip.samples.data(), clip.frames(), 4, 16000, array, near_field);
    ASSERT_TRUE(far.success && near.success);
    // The far-field model is biased by the source's 1.5 m (the array is not symmetric) ...
    EXPECT_NEAR(far.azimuth_deg, azimuth, 0.35);
    // ... the spherical-wave model at the right distance is not.
    EXPECT_NEAR(near.azimuth_deg, azimuth, 0.05);
    EXPECT_GT(near.confidence, 0.5);
  }
}

TEST(SimulatedRoom, NearEndFireTheBracketedSearchTakesOver) {
  // Close to +-90 deg P is flat in azimuth and the whole-sample grid cannot tell 80 from 90 deg:
  // Newton alone stalled at the range end (regression: 80 -> 87 deg).
  const MicArray array = MicArray::kinect_v1();
  for (double azimuth : {-80.0, -70.0, 80.0, 88.0}) {
    const AudioClip clip = simulated(azimuth, 0.0, 30, 3, 0.5);
    const DoaEstimate e = estimate_doa(clip.samples.data(), clip.frames(), 4, 16000, array);
    ASSERT_TRUE(e.success);
    EXPECT_NEAR(e.azimuth_deg, azimuth, 0.5);
  }
}

TEST(SimulatedRoom, ConfidenceFallsAsConditionsGetWorse) {
  const MicArray array = MicArray::kinect_v1();
  SrpPhat srp(array);
  const auto mean_confidence = [&](double rt60, double snr) {
    double sum = 0;
    int n = 0;
    for (double azimuth : {-30.0, -7.0, 3.0, 20.0}) {
      const AudioClip clip = simulated(azimuth, rt60, snr, 21, 1.0);
      for (size_t start = 0; start + 8000 <= clip.frames(); start += 8000) {
        sum += estimate_doa(srp, clip.samples.data() + start * 4, 8000, 4, 16000, DoaOptions{}).confidence;
        ++n;
      }
    }
    return sum / n;
  };
  const double clean = mean_confidence(0.0, 30), snr10 = mean_confidence(0.0, 10),
               snr0 = mean_confidence(0.0, 0);
  const double rt3 = mean_confidence(0.3, 30), rt6 = mean_confidence(0.6, 30);
  std::printf("confidence: clean %.3f, SNR 10 %.3f, SNR 0 %.3f, RT60 0.3 %.3f, RT60 0.6 %.3f\n", clean, snr10,
              snr0, rt3, rt6);
  EXPECT_GT(clean, snr10);
  EXPECT_GT(snr10, snr0);
  EXPECT_GT(clean, rt3);
  EXPECT_GT(rt3, rt6);
}

// The reference's espeak-ng sentence (dry, mono) with its mean power; nullopt when absent.
struct DrySpeech {
  AudioClip clip;
  double mean_power = 0;
};

std::optional<DrySpeech> reference_dry_speech() {
  const auto wav = rigsense::testing::reference_path("audio_sim/dry_speech16k.wav");
  if (!wav) return std::nullopt;
  DrySpeech dry{read_wav(wav->string())};
  for (float v : dry.clip.samples) dry.mean_power += double(v) * v;
  dry.mean_power /= double(dry.clip.samples.size());
  return dry;
}

struct PairedRmse {
  double rmse = 0, rmse_other = 0;
  int blocks = 0, noise_weighted = 0;  ///< noise_weighted: blocks `srp` weighted by eq. 6b
};

// RMSE of two estimators on the same 0.5 s blocks: the sentence rendered by this project's
// simulator (not the reference's; seed 31, 1.5 m) at 9 angles -80..80 deg, the blocks chosen by
// the reference's speech-activity rule on the dry signal.
PairedRmse paired_block_rmse(const DrySpeech& dry, double rt60_s, double snr_db, SrpPhat& srp,
                             const DoaOptions& options, SrpPhat& other, const DoaOptions& other_options) {
  const MicArray array = MicArray::kinect_v1();
  const std::vector<float>& x = dry.clip.samples;
  PairedRmse out;
  double sum2 = 0, sum2_other = 0;
  for (double azimuth : {-80.0, -45.0, -20.0, -10.0, 0.0, 10.0, 20.0, 45.0, 80.0}) {
    RoomOptions room;
    room.rt60_s = rt60_s;
    room.snr_db = snr_db;
    room.seed = 31;
    const AudioClip clip = simulate_room(x, array, azimuth, 1.5, room);
    for (size_t start = 0; start + 8000 < clip.frames(); start += 8000) {
      double energy = 0;
      for (size_t i = start; i < start + 8000; ++i) energy += double(x[i]) * x[i];
      if (energy / 8000 < 0.1 * dry.mean_power) continue;
      const float* block = clip.samples.data() + start * 4;
      const DoaEstimate e = estimate_doa(srp, block, 8000, 4, 16000, options);
      out.noise_weighted += srp.locate().noise_weighted;
      const DoaEstimate o = estimate_doa(other, block, 8000, 4, 16000, other_options);
      EXPECT_TRUE(e.success && o.success) << azimuth;
      sum2 += (e.azimuth_deg - azimuth) * (e.azimuth_deg - azimuth);
      sum2_other += (o.azimuth_deg - azimuth) * (o.azimuth_deg - azimuth);
      ++out.blocks;
    }
  }
  out.rmse = std::sqrt(sum2 / out.blocks);
  out.rmse_other = std::sqrt(sum2_other / out.blocks);
  return out;
}

TEST(SimulatedRoom, NoiseAwareWeightingAtTenDecibels) {
  // RT60 0.3 s, white noise at 10 dB below the mean speech power: most bins are noise-dominated
  // (speech has most of its energy below 2 kHz) and few pass the onset test. The noise-aware
  // weighting (noise floor per bin from the block's frames, onsets of the noise-subtracted
  // power, spectral-subtraction gain) must beat the onset weighting alone.
  const auto dry = reference_dry_speech();
  if (!dry) GTEST_SKIP() << "reference absent: audio_sim/dry_speech16k.wav";
  const MicArray array = MicArray::kinect_v1();
  DoaOptions plain;
  plain.srp.noise_floor_percentile = 0;  // the onset weighting alone (before the noise-aware one)
  SrpPhat srp(array), srp_plain(array, plain.srp);
  const PairedRmse r = paired_block_rmse(*dry, 0.3, 10, srp, DoaOptions{}, srp_plain, plain);
  std::printf(
      "RT60 0.3 s, SNR 10 dB, %d blocks (%d noise-weighted): RMSE %.3f deg, onset weighting alone %.3f deg\n",
      r.blocks, r.noise_weighted, r.rmse, r.rmse_other);
  EXPECT_GT(r.noise_weighted, r.blocks / 2);
  EXPECT_LE(r.rmse, 2.3);  // measured 1.92 (the onset weighting alone: 2.86)
  EXPECT_LT(r.rmse, 0.8 * r.rmse_other);
}

TEST(SimulatedRoom, CoherenceWeightingInNoisyRooms) {
  // The coherent-to-diffuse ratio weighting of noise-limited blocks (SrpPhatOptions::
  // coherence_memory; docs/audio.md, eq. 6c): each pair's weight times CDR / (1 + CDR) from its
  // recursively smoothed coherence. The noise and the late tail of this simulator are independent
  // per microphone, so their bins read a low coherence and lose weight; the direct sound keeps
  // its. Against the noise-aware weighting alone (coherence_memory = 0, the previous default), on
  // the project's simulator and the reference's espeak-ng sentence, 9 angles -80..80 deg.
  const auto dry = reference_dry_speech();
  if (!dry) GTEST_SKIP() << "reference absent: audio_sim/dry_speech16k.wav";
  const MicArray array = MicArray::kinect_v1();
  DoaOptions without;
  without.srp.coherence_memory = 0;
  SrpPhat srp(array), srp_without(array, without.srp);
  struct Case {
    double rt60_s, snr_db, max_rmse_deg;
  };
  for (const Case c : {Case{0.3, 0, 5.8}, Case{0.6, 0, 9.6}}) {
    const PairedRmse r = paired_block_rmse(*dry, c.rt60_s, c.snr_db, srp, DoaOptions{}, srp_without, without);
    std::printf(
        "RT60 %.1f s, SNR %.0f dB, %d blocks: RMSE %.3f deg, without the coherence weighting %.3f deg\n",
        c.rt60_s, c.snr_db, r.blocks, r.rmse, r.rmse_other);
    EXPECT_LE(r.rmse, c.max_rmse_deg);
    EXPECT_LT(r.rmse, r.rmse_other);
  }
}

TEST(BadInput, ClearErrorsOrNoDirection) {
  const MicArray array = MicArray::kinect_v1();
  const AudioClip clip = simulated(20, 0.0, 30, 2, 0.5);
  // A mono recording for a 4-microphone array.
  EXPECT_THROW(estimate_doa(clip.samples.data(), clip.frames(), 1, 16000, array), InvalidArgument);
  // The wrong sample rate.
  EXPECT_THROW(estimate_doa(clip.samples.data(), clip.frames(), 4, 48000, array), InvalidArgument);
  // NaN samples.
  std::vector<float> with_nan = clip.samples;
  with_nan[1234] = std::nanf("");
  EXPECT_THROW(estimate_doa(with_nan.data(), clip.frames(), 4, 16000, array), InvalidArgument);
  // Silence (digital and below the gate): no direction.
  std::vector<float> silence(clip.samples.size(), 0.f);
  DoaEstimate e = estimate_doa(silence.data(), clip.frames(), 4, 16000, array);
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.status, DoaStatus::too_quiet);
  EXPECT_TRUE(std::isnan(e.azimuth_deg));
  EXPECT_EQ(e.confidence, 0.0);
  std::vector<float> quiet = clip.samples;
  for (float& v : quiet) v *= 1e-4f;  // about -85 dBFS
  EXPECT_FALSE(estimate_doa(quiet.data(), clip.frames(), 4, 16000, array).success);
  // Clipped: the same block driven 20x into full scale.
  std::vector<float> clipped = clip.samples;
  for (float& v : clipped) v = std::clamp(v * 20.f, -1.f, 1.f);
  e = estimate_doa(clipped.data(), clip.frames(), 4, 16000, array);
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.status, DoaStatus::clipped);
  // Shorter than one frame.
  EXPECT_EQ(estimate_doa(clip.samples.data(), 100, 4, 16000, array).status, DoaStatus::too_short);
  // Bad options and arrays.
  DoaOptions bad;
  bad.srp.hop_length = 0;
  EXPECT_THROW(estimate_doa(clip.samples.data(), clip.frames(), 4, 16000, array, bad), InvalidArgument);
  MicArray one = array;
  one.positions_m.resize(1);
  EXPECT_THROW(estimate_doa(clip.samples.data(), clip.frames(), 1, 16000, one), InvalidArgument);
}

TEST(Streaming, PerFrameAndBlockEstimatesFromOddSizedBuffers) {
  const MicArray array = MicArray::kinect_v1();
  const AudioClip clip = simulated(-12, 0.3, 20, 4, 2.0);
  StreamingDoa per_frame(array, DoaOptions{}, 1), per_block(array, DoaOptions{}, 59);
  std::vector<DoaEstimate> frames, blocks;
  DoaSmoother smoother(0.5);
  double smoothed = std::nan("");
  for (size_t start = 0; start < clip.frames(); start += 777) {  // libfreenect-like odd buffers
    const size_t n = std::min<size_t>(777, clip.frames() - start);
    for (const auto& e : per_frame.push(clip.samples.data() + start * 4, n)) {
      frames.push_back(e);
      const DoaEstimate s = smoother.update(e, e.time_s);
      if (s.success) smoothed = s.azimuth_deg;
    }
    for (const auto& e : per_block.push(clip.samples.data() + start * 4, n)) blocks.push_back(e);
  }
  EXPECT_EQ(frames.size(), (clip.frames() - 512) / 128 + 1);
  ASSERT_GE(blocks.size(), 3u);
  for (const auto& e : blocks) {
    ASSERT_TRUE(e.success);
    EXPECT_NEAR(e.azimuth_deg, -12, 2.0);
  }
  int good = 0, with_direction = 0;
  for (const auto& e : frames) {
    if (!e.success) continue;
    ++with_direction;
    good += std::abs(e.azimuth_deg + 12) < 5;
  }
  EXPECT_GT(with_direction, int(frames.size()) / 2);
  EXPECT_GT(double(good) / with_direction, 0.8);  // each with a fading 0.1 s history
  EXPECT_NEAR(smoothed, -12, 2.0);
}

TEST(SrpPhat, PlannedFrameTransformsEqualCvDftAndCopiesPlanTheirOwn) {
  // The oracle: cv::dft with DFT_ROWS on the same rows, to the bit.
  cv::Mat rows(4, 512, CV_32F), expected, planned(4, 512, CV_32F), copied(4, 512, CV_32F);
  cv::randu(rows, -1.f, 1.f);
  cv::dft(rows, expected, cv::DFT_ROWS);
  detail::RowDftPlan plan(4, 512);
  plan.apply(rows, planned);
  EXPECT_EQ(cv::norm(planned, expected, cv::NORM_INF), 0.0);
  const detail::RowDftPlan copy = plan;  // its own scratch buffers
  copy.apply(rows, copied);
  EXPECT_EQ(cv::norm(copied, expected, cv::NORM_INF), 0.0);
  cv::Mat wrong(4, 256, CV_32F);
  EXPECT_THROW(plan.apply(wrong, planned), InvalidArgument);
  EXPECT_THROW(plan.apply(rows, rows), InvalidArgument);
  // Double precision (the MFCC frames), one row.
  cv::Mat row64(1, 512, CV_64F), expected64, planned64(1, 512, CV_64F);
  cv::randu(row64, -1.0, 1.0);
  cv::dft(row64, expected64, cv::DFT_ROWS);
  detail::RowDftPlan(1, 512, CV_64F).apply(row64, planned64);
  EXPECT_EQ(cv::norm(planned64, expected64, cv::NORM_INF), 0.0);
  EXPECT_THROW(plan.apply(row64, planned64), InvalidArgument);
  EXPECT_THROW(detail::RowDftPlan(1, 512, CV_8U), InvalidArgument);

  // A copied SrpPhat (e.g. one per thread) estimates exactly as the original.
  const AudioClip clip = simulated(17, 0.3, 20, 4, 1.0);
  SrpPhat original(MicArray::kinect_v1());
  SrpPhat duplicate = original;
  original.add_block(clip.samples.data(), 8000);
  duplicate.add_block(clip.samples.data(), 8000);
  const SrpPeak a = original.locate(), b = duplicate.locate();
  ASSERT_TRUE(a.success);
  EXPECT_EQ(a.azimuth_rad, b.azimuth_rad);
  EXPECT_EQ(a.confidence, b.confidence);
  EXPECT_NEAR(a.azimuth_rad * 180 / M_PI, 17, 3.0);
}

TEST(Smoother, WeightsByConfidenceAndForgetsOverTime) {
  DoaSmoother smoother(1.0);
  DoaEstimate a;
  a.success = true;
  a.confidence = 0.9;
  a.azimuth_rad = 0.1;
  DoaEstimate b = a;
  b.confidence = 0.1;
  b.azimuth_rad = -0.5;
  smoother.update(a, 0.0);
  const DoaEstimate s = smoother.update(b, 0.0);  // same time: plain confidence weighting
  EXPECT_NEAR(s.azimuth_rad, (0.9 * 0.1 + 0.1 * -0.5) / 1.0, 1e-12);
  DoaEstimate silent;
  const DoaEstimate later = smoother.update(silent, 10.0);
  EXPECT_LT(later.confidence, 0.01);
}

}  // namespace
}  // namespace rigsense::audio
