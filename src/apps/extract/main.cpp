// rigsense-extract: the face chain over a video, an image folder, a camera or a recorded session,
// one row per frame and face (issue 28, docs/extract.md). The chain is face::FaceExtractor's (the
// library's detector / FaceTracker, SDM landmarks, head pose, IDO + refiner eye centres, gaze
// angles); this file reads the frames, writes the rows, the annotated frames and the progress.
//
//   rigsense-extract INPUT --out DIR [--format csv|jsonl] [--columns LIST] [--annotate] [--quiet] ...
//
// Exit codes: 0 done; 2 an unreadable input or a bad argument (the message names it); 1 any other
// failure (a model that does not load, an output that cannot be written).
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annotate.hpp"
#include "bodies.hpp"
#include "columns.hpp"
#include "rigsense/core/errors.hpp"
#include "rigsense/face/face_extractor.hpp"
#include "rigsense/face/face_recognizer.hpp"
#include "rigsense/world/session.hpp"

namespace fs = std::filesystem;
using namespace rigsense;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

/// An input problem: exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string program_name() {
  const char* prog = std::getenv("RIGSENSE_EXTRACT_PROG");
  return prog && *prog ? prog : "rigsense-extract";
}

void print_help() {
  std::cout
      << "usage: " << program_name()
      << " INPUT --out DIR [--format csv|jsonl] [--columns LIST] [--annotate] [--quiet]\n"
         "       [--mode auto|video|photos] [--max-frames N] [--max-faces N] [--detect-every N]\n"
         "       [--equalize] [--no-refiner] [--fx F --fy F --cx C --cy C] [--fps F]\n"
         "       [--landmark-model NAME|FILE] [--photo-detector cascades|neural]\n"
         "       [--identity-model FILE] [--expression-model FILE] [--body]\n"
         "\n"
         "The rigsense face chain (face detection / FaceTracker, SDM landmarks, head pose, IDO +\n"
         "refiner eye centres, gaze angles) over INPUT, one row per frame and face (docs/extract.md).\n"
         "\n"
         "INPUT: a video file (anything OpenCV's VideoCapture reads), a folder of images (sorted by\n"
         "name), a camera index (0, 1, ...), or a recorded session folder (session.json: every colour\n"
         "stream, with the rig's intrinsics, one output per camera).\n"
         "\n"
         "  --out DIR          where DIR/<name>.csv (or .jsonl) goes; created if missing\n"
         "  --format F         csv (default) or jsonl (one JSON object per row)\n"
         "  --columns LIST     comma-separated column names, a trailing * for a prefix (x_*,eye_left_*);\n"
         "                     default: all, in the documented order\n"
         "  --annotate         also write DIR/<name>_annotated.mp4 (videos, cameras, sessions) or\n"
         "                     DIR/<name>_annotated/ (image folders): boxes with ids, landmarks, eye\n"
         "                     centres, gaze rays, head-pose axes\n"
         "  --quiet            no progress and no summary (errors still go to stderr)\n"
         "  --mode M           video: FaceTracker over consecutive frames (default for videos,\n"
         "                     cameras, sessions); photos: every image detected on its own with the\n"
         "                     photo detector (default for image folders); auto: by the input\n"
         "  --max-frames N     stop after N frames (a camera runs until Ctrl-C without it)\n"
         "  --max-faces N      faces per frame (default 1); video: N > 1 follows up to N faces at once,\n"
         "                     one FaceTracker each\n"
         "  --detect-every N   video: frames between full detections (FaceTracker, default 10)\n"
         "  --equalize         video: histogram equalisation before the cascade (default off, as in the\n"
         "                     runner: on small faces in a textured room it loses them)\n"
         "  --no-refiner       eye centres from the IDO alone, without the pupil refiner\n"
         "  --fx/--fy/--cx/--cy  intrinsics for the head pose (default: fx = fy = 500 w / 640, centre)\n"
         "  --fps F            image folders: timestamp_s = frame / F (default: nan)\n"
         "  --landmark-model M default, turned, or an .rsm file\n"
         "  --photo-detector D photos: cascades (default: alt2 checked by LBP, then frontalface_default)\n"
         "                     or neural (BlazeFace, then the cascades where it finds no face)\n"
         "  --identity-model F   a FaceRecognizer model (LBP + SVM): identity_label, identity_probability\n"
         "                     of each face, recognised in the square of twice the landmarks' extent\n"
         "  --expression-model F the same for expression_label, expression_probability\n"
         "  --body             also body keypoints (BlazePose, PoseEstimator: track for videos, detect\n"
         "                     for photos): DIR/<name>.bodies.csv (or .jsonl), one row per frame and\n"
         "                     person; --annotate draws the skeletons. Needs scripts/fetch-pose-model;\n"
         "                     about 20-30 ms a frame more on one core\n"
         "\n"
         "Exit status: 0 done, 2 unreadable input or bad argument, 1 other failure.\n";
}

struct Args {
  std::string input, out, format = "csv", columns, mode = "auto", landmark_model, photo_detector = "cascades";
  std::string identity_model, expression_model;
  bool annotate = false, quiet = false, equalize = false, no_refiner = false, body = false;
  long long max_frames = 0;
  int max_faces = 1, detect_every = -1;
  double fx = 0, fy = 0, cx = kNaN, cy = kNaN, fps = 0;
};

double parse_number(const std::string& flag, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw InvalidArgument(flag + ": must be a number, got '" + text + "'");
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw InvalidArgument(s + ": needs a value");
      return argv[++i];
    };
    if (s == "--out") {
      a.out = value();
    } else if (s == "--format") {
      a.format = value();
      if (a.format != "csv" && a.format != "jsonl")
        throw InvalidArgument("--format: must be csv or jsonl, got '" + a.format + "'");
    } else if (s == "--columns") {
      a.columns = value();
    } else if (s == "--annotate") {
      a.annotate = true;
    } else if (s == "--quiet" || s == "-q") {
      a.quiet = true;
    } else if (s == "--mode") {
      a.mode = value();
      if (a.mode != "auto" && a.mode != "video" && a.mode != "photos")
        throw InvalidArgument("--mode: must be auto, video or photos, got '" + a.mode + "'");
    } else if (s == "--max-frames") {
      a.max_frames = (long long)parse_number(s, value());
    } else if (s == "--max-faces") {
      a.max_faces = int(parse_number(s, value()));
    } else if (s == "--detect-every") {
      a.detect_every = int(parse_number(s, value()));
    } else if (s == "--equalize") {
      a.equalize = true;
    } else if (s == "--no-refiner") {
      a.no_refiner = true;
    } else if (s == "--fx") {
      a.fx = parse_number(s, value());
    } else if (s == "--fy") {
      a.fy = parse_number(s, value());
    } else if (s == "--cx") {
      a.cx = parse_number(s, value());
    } else if (s == "--cy") {
      a.cy = parse_number(s, value());
    } else if (s == "--fps") {
      a.fps = parse_number(s, value());
    } else if (s == "--landmark-model") {
      a.landmark_model = value();
    } else if (s == "--identity-model") {
      a.identity_model = value();
    } else if (s == "--expression-model") {
      a.expression_model = value();
    } else if (s == "--body") {
      a.body = true;
    } else if (s == "--photo-detector") {
      a.photo_detector = value();
      face::photo_face_detector_from_name(a.photo_detector, "--photo-detector");
    } else if (!s.empty() && s[0] == '-' && s != "-") {
      throw InvalidArgument(s + ": unknown option (--help lists them)");
    } else if (a.input.empty()) {
      a.input = s;
    } else {
      throw InvalidArgument("INPUT: given twice ('" + a.input + "' and '" + s + "')");
    }
  }
  if (a.input.empty())
    throw InvalidArgument("INPUT: missing (a video, an image folder, a camera index or a session)");
  if (a.out.empty()) throw InvalidArgument("--out: missing (the output folder)");
  if (a.max_faces < 1) throw InvalidArgument("--max-faces: must be at least 1");
  if (a.max_frames < 0) throw InvalidArgument("--max-frames: must not be negative");
  return a;
}

/// The recognisers' model files load and are trained; InvalidArgument naming the option and the
/// file otherwise (exit 2: they are arguments).
void check_models(const Args& a) {
  for (const auto& [flag, path] :
       {std::pair<std::string, std::string>{"--identity-model", a.identity_model},
        std::pair<std::string, std::string>{"--expression-model", a.expression_model}}) {
    if (path.empty()) continue;
    std::string why;
    try {
      if (!face::FaceRecognizer::load(path).trained()) why = path + ": the model is not trained";
    } catch (const std::exception& e) {
      why = e.what();
      if (why.rfind(path, 0) != 0) why = path + ": " + why;  // FaceRecognizer::load's start with it
    }
    if (!why.empty()) throw InvalidArgument(flag + ": " + why);
  }
}

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  for (const char* e :
       {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".pbm", ".webp", ".jp2"})
    if (ext == e) return true;
  return false;
}

/// Frames, one at a time. `next` false at the end; a frame that does not decode comes back empty
/// (a broken frame, a row with success 0).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual bool next(cv::Mat& image, extract::FrameInfo& info) = 0;
  virtual long long total() const { return -1; }  ///< -1 unknown
  virtual double fps() const { return 0; }        ///< for the annotated video (0 unknown)
  std::string name;
  std::optional<geometry::Intrinsics<double>> intrinsics;  ///< from a session's rig
  bool photos = false;                                     ///< --mode auto: photos
  std::string warning;                                     ///< e.g. a video that ended early
  cv::Mat display;  ///< what --annotate draws on when it is not the chain's image (set by next)
};

class VideoSource final : public FrameSource {
 public:
  VideoSource(cv::VideoCapture capture, bool camera) : capture_(std::move(capture)), camera_(camera) {
    const double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    total_ = camera_ || !(n > 0) ? -1 : (long long)std::llround(n);
    fps_ = capture_.get(cv::CAP_PROP_FPS);
  }
  bool next(cv::Mat& image, extract::FrameInfo& info) override {
    if (!capture_.read(image) || image.empty()) {
      if (total_ > 0 && frame_ < total_)
        warning = "the video ended early: " + std::to_string(frame_) + " of " + std::to_string(total_) +
                  " frames its header announces";
      return false;
    }
    info.frame = frame_;
    const double ms = capture_.get(cv::CAP_PROP_POS_MSEC);
    info.timestamp_s =
        camera_ ? seconds_since_start() : (fps_ > 0 ? frame_ / fps_ : (ms >= 0 ? ms / 1000 : kNaN));
    info.source.clear();
    ++frame_;
    return true;
  }
  long long total() const override { return total_; }
  double fps() const override { return fps_ > 0 && fps_ < 1000 ? fps_ : 0; }

 private:
  double seconds_since_start() {
    const auto now = std::chrono::steady_clock::now();
    if (frame_ == 0) start_ = now;
    return std::chrono::duration<double>(now - start_).count();
  }
  cv::VideoCapture capture_;
  bool camera_;
  long long total_ = -1, frame_ = 0;
  double fps_ = 0;
  std::chrono::steady_clock::time_point start_;
};

/// Images by path (an image folder, or a session's colour stream with its timestamps).
class ImageListSource final : public FrameSource {
 public:
  ImageListSource(std::vector<fs::path> files, std::vector<double> timestamps, double fps)
      : files_(std::move(files)), timestamps_(std::move(timestamps)), fps_(fps) {}
  bool next(cv::Mat& image, extract::FrameInfo& info) override {
    if (i_ >= files_.size()) return false;
    // Image folders: the chain sees the decoder's grey, as the library's evaluations read photos
    // (cv::IMREAD_GRAYSCALE differs from BGR -> grey by a grey level or two on a few % of a JPEG's
    // pixels, enough to move a cascade box by a pixel); the colour image is decoded for drawing.
    image = cv::imread(files_[i_].string(), decode_grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    display = decode_grey && want_display ? cv::imread(files_[i_].string(), cv::IMREAD_COLOR) : cv::Mat();
    info.frame = (long long)i_;
    info.timestamp_s = i_ < timestamps_.size() ? timestamps_[i_] : (fps_ > 0 ? i_ / fps_ : kNaN);
    info.source = files_[i_].filename().string();
    ++i_;
    return true;
  }
  long long total() const override { return (long long)files_.size(); }
  double fps() const override {
    if (fps_ > 0) return fps_;
    if (timestamps_.size() >= 2 && timestamps_.back() > timestamps_.front())
      return (timestamps_.size() - 1) / (timestamps_.back() - timestamps_.front());
    return 0;
  }
  bool decode_grey = false;   ///< the chain's image decoded as grey (image folders)
  bool want_display = false;  ///< also decode the colour image into `display` (--annotate)

 private:
  std::vector<fs::path> files_;
  std::vector<double> timestamps_;
  double fps_;
  std::size_t i_ = 0;
};

/// Every source INPUT names; InputError naming it when it cannot be read.
std::vector<std::unique_ptr<FrameSource>> open_input(const Args& args) {
  std::vector<std::unique_ptr<FrameSource>> sources;
  const fs::path input(args.input);
  std::error_code error;
  const bool is_index = !args.input.empty() && args.input.size() <= 3 &&
                        std::all_of(args.input.begin(), args.input.end(), ::isdigit) &&
                        !fs::exists(input, error);
  if (is_index) {
    cv::VideoCapture capture(std::stoi(args.input));
    if (!capture.isOpened()) throw InputError(args.input + ": cannot open camera " + args.input);
    auto s = std::make_unique<VideoSource>(std::move(capture), true);
    s->name = "camera" + args.input;
    sources.push_back(std::move(s));
    return sources;
  }
  if (!fs::exists(input, error)) throw InputError(args.input + ": no such file or folder");
  if (fs::is_directory(input, error)) {
    if (fs::exists(input / "session.json", error)) {
      world::Session session;
      try {
        session = world::open_session(input);
      } catch (const std::exception& e) {
        throw InputError(args.input + ": not a readable session: " + e.what());
      }
      for (const auto& stream : session.streams) {
        if (stream.kind != world::StreamKind::colour || stream.frames.empty()) continue;
        std::vector<fs::path> files;
        std::vector<double> stamps;
        for (const auto& f : stream.frames) files.push_back(f.file), stamps.push_back(f.timestamp_s);
        auto s = std::make_unique<ImageListSource>(std::move(files), std::move(stamps), 0.0);
        s->name = stream.sensor;
        for (const auto& sensor : session.rig.sensors) {
          if (sensor.id == stream.sensor) s->intrinsics = sensor.colour.intrinsics();
        }
        sources.push_back(std::move(s));
      }
      if (sources.empty()) throw InputError(args.input + ": the session has no colour stream with frames");
      return sources;
    }
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(input, error)) {
      if (entry.is_regular_file(error) && is_image_file(entry.path())) files.push_back(entry.path());
    }
    if (error) throw InputError(args.input + ": cannot list the folder: " + error.message());
    if (files.empty())
      throw InputError(args.input + ": no image files in the folder (jpg, png, bmp, tif, ...)");
    std::sort(files.begin(), files.end());
    auto s = std::make_unique<ImageListSource>(std::move(files), std::vector<double>{}, args.fps);
    s->name = fs::absolute(input).lexically_normal().filename().string();
    if (s->name.empty()) s->name = fs::absolute(input).lexically_normal().parent_path().filename().string();
    s->photos = true;
    s->decode_grey = true;
    s->want_display = args.annotate || args.body;
    sources.push_back(std::move(s));
    return sources;
  }
  if (is_image_file(input)) {
    if (cv::imread(input.string()).empty()) throw InputError(args.input + ": cannot read the image");
    auto s = std::make_unique<ImageListSource>(std::vector<fs::path>{input}, std::vector<double>{}, args.fps);
    s->name = input.stem().string();
    s->photos = true;
    s->decode_grey = true;
    s->want_display = args.annotate || args.body;
    sources.push_back(std::move(s));
    return sources;
  }
  cv::VideoCapture capture;
  try {
    capture.open(input.string());
  } catch (const cv::Exception&) {
  }
  if (!capture.isOpened())
    throw InputError(args.input + ": cannot open the video (not a format OpenCV reads?)");
  auto s = std::make_unique<VideoSource>(std::move(capture), false);
  s->name = input.stem().string();
  sources.push_back(std::move(s));
  return sources;
}

std::string clock_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long long s = (long long)std::llround(seconds);
  char buffer[32];
  if (s >= 3600)
    std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%02lld:%02lld", s / 60, s % 60);
  return buffer;
}

/// The progress line on a terminal: frames, rate, ETA (at most 4 updates a second).
class Progress {
 public:
  Progress(bool show, std::string name, long long total)
      : show_(show), name_(std::move(name)), total_(total), start_(std::chrono::steady_clock::now()) {}
  void update(long long done, bool force = false) {
    if (!show_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? done / elapsed : 0;
    char line[256];
    if (total_ > 0) {
      const int width = 24, filled = int(width * std::min<long long>(done, total_) / total_);
      std::snprintf(line, sizeof line, "\r%s [%s%s] %lld/%lld  %.1f frames/s  ETA %s ", name_.c_str(),
                    std::string(std::size_t(filled), '#').c_str(),
                    std::string(std::size_t(width - filled), '.').c_str(), done, total_, rate,
                    clock_text(rate > 0 ? (total_ - done) / rate : kNaN).c_str());
    } else {
      std::snprintf(line, sizeof line, "\r%s %lld frames  %.1f frames/s  %s elapsed ", name_.c_str(), done,
                    rate, clock_text(elapsed).c_str());
    }
    std::cerr << line << std::flush;
  }
  void finish(long long done) {
    if (!show_) return;
    update(done, true);
    std::cerr << '\n';
  }

 private:
  bool show_;
  std::string name_;
  long long total_;
  std::chrono::steady_clock::time_point start_, last_{};
};

face::FaceExtractorOptions extractor_options(const Args& args, bool photos) {
  face::FaceExtractorOptions o;
  o.mode = photos ? face::ExtractionMode::photos : face::ExtractionMode::video;
  o.max_faces = args.max_faces;
  o.landmark_model = args.landmark_model;
  o.photo_detector = face::photo_face_detector_from_name(args.photo_detector, "--photo-detector");
  o.tracker.landmark_model = args.landmark_model;
  o.refine_pupils = !args.no_refiner;
  o.identity_model = args.identity_model;
  o.expression_model = args.expression_model;
  if (args.detect_every > 0) o.tracker.detect_every = args.detect_every;
  // The runner's camera_selection module's choice (src/rig/module_camera_selection.cpp).
  o.tracker.detector.equalize_histogram = args.equalize;
  return o;
}

std::optional<geometry::Intrinsics<double>> intrinsics_of(const Args& args, const FrameSource& source,
                                                          const cv::Size& size) {
  if (args.fx > 0) {
    geometry::Intrinsics<double> k;
    k.fx = args.fx;
    k.fy = args.fy > 0 ? args.fy : args.fx;
    k.cx = std::isfinite(args.cx) ? args.cx : (size.width - 1) / 2.0;
    k.cy = std::isfinite(args.cy) ? args.cy : (size.height - 1) / 2.0;
    k.width = size.width;
    k.height = size.height;
    return k;
  }
  return source.intrinsics;
}

/// Runs one source to its output; returns the frames done.
long long run_source(const Args& args, FrameSource& source, const fs::path& out_dir) {
  const bool photos = args.mode == "photos" || (args.mode == "auto" && source.photos);
  face::FaceExtractor extractor(extractor_options(args, photos));
  const auto format = args.format == "jsonl" ? extract::Format::jsonl : extract::Format::csv;
  const std::string extension = format == extract::Format::csv ? ".csv" : ".jsonl";
  const fs::path out_file = out_dir / (source.name + extension);
  const extract::ColumnSelection columns = extract::select_columns(args.columns);
  extract::TableWriter<face::ExtractedFace> writer(out_file.string(), format, columns.faces);
  std::unique_ptr<extract::BodyExtractor> bodies;
  std::unique_ptr<extract::TableWriter<extract::BodyRow>> body_writer;
  const fs::path body_file = out_dir / (source.name + ".bodies" + extension);
  if (args.body) {
    try {
      bodies = std::make_unique<extract::BodyExtractor>(photos);
    } catch (const FileError& e) {  // the pose models are not fetched: an argument that cannot be met
      throw InvalidArgument(std::string("--body: ") + e.what());
    }
    body_writer =
        std::make_unique<extract::TableWriter<extract::BodyRow>>(body_file.string(), format, columns.bodies);
  }

  const bool image_folder = source.photos;
  const fs::path annotated_dir = out_dir / (source.name + "_annotated");
  cv::VideoWriter video;
  fs::path video_path;
  if (args.annotate && image_folder) fs::create_directories(annotated_dir);

  Progress progress(!args.quiet && isatty(STDERR_FILENO), source.name,
                    args.max_frames > 0 && source.total() > 0
                        ? std::min<long long>(args.max_frames, source.total())
                    : args.max_frames > 0 ? args.max_frames
                                          : source.total());
  long long done = 0, with_face = 0, with_person = 0, broken = 0;
  cv::Mat image;
  extract::FrameInfo info;
  while (!g_stop && (args.max_frames == 0 || done < args.max_frames) && source.next(image, info)) {
    const std::optional<geometry::Intrinsics<double>> k =
        image.empty() ? std::nullopt : intrinsics_of(args, source, image.size());
    const std::vector<face::ExtractedFace> faces = extractor.process(image, k);
    bool found = false;
    for (const auto& f : faces) {
      writer.write(info, f);
      found |= f.success;
    }
    with_face += found;
    broken += image.empty();
    // The body network sees colour: the decoded colour image of a photograph (the face chain's is grey).
    const cv::Mat& colour = source.display.empty() ? image : source.display;
    std::vector<extract::BodyRow> people;
    if (bodies) {
      people = bodies->process(image.empty() ? cv::Mat() : colour);
      for (const auto& p : people) body_writer->write(info, p);
      with_person += people.front().person_id >= 0;
    }
    if (args.annotate && !image.empty()) {
      const cv::Mat drawn =
          extract::annotate(colour, faces, k ? *k : face::intrinsics_for_image_size(image.size()), people);
      if (image_folder) {
        const fs::path target = annotated_dir / info.source;
        if (!cv::imwrite(target.string(), drawn))
          throw FileError(target.string() + ": cannot write the image");
      } else {
        if (!video.isOpened()) {
          const double fps = source.fps() > 0 ? source.fps() : 15.0;
          video_path = out_dir / (source.name + "_annotated.mp4");
          video.open(video_path.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, drawn.size());
          if (!video.isOpened()) {
            video_path = out_dir / (source.name + "_annotated.avi");
            video.open(video_path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, drawn.size());
          }
          if (!video.isOpened()) throw FileError(video_path.string() + ": cannot write the annotated video");
        }
        video.write(drawn);  // a frame of another size is dropped by the writer
      }
    }
    ++done;
    progress.update(done);
  }
  progress.finish(done);
  writer.flush();
  if (body_writer) body_writer->flush();
  if (!source.warning.empty())
    std::cerr << program_name() << ": " << args.input << ": " << source.warning << '\n';
  if (!args.quiet) {
    std::cerr << source.name << ": " << done << " frames, " << with_face << " with a face"
              << (bodies ? ", " + std::to_string(with_person) + " with a person" : std::string())
              << (broken ? ", " + std::to_string(broken) + " unreadable" : std::string()) << " -> "
              << out_file.string();
    if (body_writer) std::cerr << ", " << body_file.string();
    if (video.isOpened()) std::cerr << ", " << video_path.string();
    if (args.annotate && image_folder) std::cerr << ", " << annotated_dir.string() << "/";
    std::cerr << '\n';
  }
  return done;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      print_help();
      return 0;
    }
  }
  Args args;
  try {
    args = parse(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << program_name() << ": " << e.what() << "\n(" << program_name() << " --help for the usage)\n";
    return 2;
  }
  std::vector<std::unique_ptr<FrameSource>> sources;
  try {
    check_models(args);
  } catch (const InvalidArgument& e) {
    std::cerr << program_name() << ": " << e.what() << '\n';
    return 2;
  }
  try {
    sources = open_input(args);
  } catch (const InputError& e) {
    std::cerr << program_name() << ": " << e.what() << '\n';
    return 2;
  }
  try {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::error_code error;
    fs::create_directories(args.out, error);
    if (error || !fs::is_directory(args.out)) throw FileError(args.out + ": cannot create the output folder");
    for (auto& source : sources) run_source(args, *source, args.out);
  } catch (const InvalidArgument& e) {
    std::cerr << program_name() << ": " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program_name() << ": " << e.what() << '\n';
    return 1;
  }
  return 0;
}
