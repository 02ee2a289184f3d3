// The session format round-trips through the writer and the reader, and bad sessions are
// reported (file and line) while what is valid still replays.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "rigsense/audio/audio_clip.hpp"
#include "rigsense/world/session.hpp"
#include "rigsense/world/session_wav.hpp"
#include "rigsense/world/session_writer.hpp"

namespace fs = std::filesystem;
using namespace rigsense;
using namespace rigsense::world;

namespace {

geometry::Rig small_rig() {
  geometry::Rig rig;
  geometry::Intrinsics<double> K{500, 500, 160, 120, 0, 320, 240};
  geometry::SensorCalibration camera;
  camera.id = "camera0";
  camera.kind = "camera";
  camera.colour = geometry::PinholeCamera<double>(K);
  geometry::SensorCalibration kinect = camera;
  kinect.id = "kinect0";
  kinect.kind = "kinect_v1";
  kinect.depth = geometry::PinholeCamera<double>(K);
  rig.sensors = {kinect, camera};
  return rig;
}

fs::path session_test_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("rigsense_test_session_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

world::Skeleton skeleton_at(double t) {
  world::Skeleton s;
  s.tracked = true;
  for (int j = 0; j < world::kJointCount; ++j) s.joints[j] = Eigen::Vector3d(j * 0.1, t, -j * 0.01);
  return s;
}

/// Writes a small session: 5 colour + 5 depth frames, 0.5 s of 4-channel audio, skeletons, a log.
fs::path write_small_session(const std::string& name) {
  const fs::path dir = session_test_dir(name);
  SessionWriterOptions options;
  options.name = name;
  options.colour_format = "png";
  SessionWriter writer(dir, small_rig(), options);
  cv::RNG rng(7);
  for (int i = 0; i < 5; ++i) {
    const double t = 0.1 * i;
    cv::Mat colour(240, 320, CV_8UC3);
    rng.fill(colour, cv::RNG::UNIFORM, 0, 255);
    writer.add_colour("camera0", t, colour);
    cv::Mat depth(240, 320, CV_16UC1, cv::Scalar(1000 + i));
    writer.add_depth("kinect0", t, depth);
    writer.add_skeleton("kinect0", t, skeleton_at(t));
    writer.add_log("results/getArmAngle", t, {1.0 * i, 2.0, 3.0, std::nan("")},
                   {"le_deg", "la_deg", "re_deg", "ra_deg"});
  }
  cv::Mat audio(8000, 4, CV_32F);
  for (int r = 0; r < audio.rows; ++r)
    for (int c = 0; c < 4; ++c) audio.at<float>(r, c) = 0.5f * std::sin(0.01f * r + c);
  writer.add_audio("kinect0", 0.0, audio.rowRange(0, 4000), 16000);
  writer.add_audio("kinect0", 0.25, audio.rowRange(4000, 8000), 16000);
  writer.set_duration(0.5);
  writer.close();
  return dir;
}

bool has_issue(const Session& session, const std::string& needle) {
  for (const auto& issue : session.issues) {
    if (issue.to_string().find(needle) != std::string::npos) return true;
  }
  return false;
}

std::string issues_text(const Session& session) {
  std::string out;
  for (const auto& i : session.issues) out += i.to_string() + "\n";
  return out;
}

}  // namespace

TEST(Session, RoundTripsEveryStream) {
  const fs::path dir = write_small_session("roundtrip");
  const Session session = open_session(dir);
  EXPECT_TRUE(session.issues.empty()) << issues_text(session);
  EXPECT_EQ(session.version, kSessionFormatVersion);
  EXPECT_EQ(session.name, "roundtrip");
  EXPECT_DOUBLE_EQ(session.duration_s, 0.5);
  ASSERT_EQ(session.rig.sensors.size(), 2u);

  const Stream* colour = session.find("camera0", StreamKind::colour);
  ASSERT_NE(colour, nullptr);
  ASSERT_EQ(colour->frames.size(), 5u);
  EXPECT_DOUBLE_EQ(colour->frames[3].timestamp_s, 0.3);
  EXPECT_EQ(read_colour(colour->frames[0]).size(), cv::Size(320, 240));

  const Stream* depth = session.find("kinect0", StreamKind::depth);
  ASSERT_NE(depth, nullptr);
  ASSERT_EQ(depth->frames.size(), 5u);
  EXPECT_EQ(read_depth(depth->frames[4]).at<std::uint16_t>(10, 10), 1004);

  const Stream* skeleton = session.find("kinect0", StreamKind::skeleton);
  ASSERT_NE(skeleton, nullptr);
  ASSERT_EQ(skeleton->skeletons.size(), 5u);
  EXPECT_NEAR((skeleton->skeletons[2].skeleton_in_sensor.joints[7] - skeleton_at(0.2).joints[7]).norm(), 0,
              1e-9);

  const Stream* audio = session.find("kinect0", StreamKind::audio);
  ASSERT_NE(audio, nullptr);
  ASSERT_TRUE(audio->audio.has_value());
  EXPECT_EQ(audio->audio->frames, 8000);
  EXPECT_EQ(audio->audio->channels, 4);
  const AudioClip clip = read_audio(*audio->audio);
  EXPECT_NEAR(clip.samples.at<float>(5000, 2), 0.5f * std::sin(0.01f * 5000 + 2), 1e-4);

  const Stream* log = session.find_log("results/getArmAngle");
  ASSERT_NE(log, nullptr);
  ASSERT_EQ(log->rows.size(), 5u);
  EXPECT_EQ(log->columns.size(), 4u);
  EXPECT_DOUBLE_EQ(log->rows[4].values[0], 4.0);
  EXPECT_TRUE(std::isnan(log->rows[4].values[3]));
  fs::remove_all(dir);
}

TEST(Session, WriterRejectsBadInput) {
  const fs::path dir = session_test_dir("writer_bad");
  SessionWriter writer(dir, small_rig());
  cv::Mat colour(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  writer.add_colour("camera0", 1.0, colour);
  EXPECT_THROW(writer.add_colour("camera0", 0.5, colour), InvalidArgument);  // backwards
  EXPECT_THROW(writer.add_colour("nosuchsensor", 2.0, colour), InvalidArgument);
  EXPECT_THROW(writer.add_depth("kinect0", 1.0, colour), InvalidArgument);  // not 16-bit
  writer.add_log("results/x", 0, {1}, {"a"});
  EXPECT_THROW(writer.add_log("results/x", 1, {1, 2}, {"a"}), InvalidArgument);
  writer.close();
  EXPECT_THROW(SessionWriter(dir, small_rig()), FileError);  // folder already holds a session
  fs::remove_all(dir);
  // A folder with other files in it is not written into: its camera0/colour.csv would be replaced.
  fs::create_directories(dir / "camera0");
  std::ofstream(dir / "camera0" / "colour.csv") << "someone else's\n";
  try {
    SessionWriter into_files(dir, small_rig());
    FAIL() << "a session was written into a folder that holds files";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("holds files already (camera0"), std::string::npos) << e.what();
  }
  std::ifstream kept(dir / "camera0" / "colour.csv");
  std::string line;
  std::getline(kept, line);
  EXPECT_EQ(line, "someone else's");
  fs::remove_all(dir);
}

TEST(Session, AnUndeclaredDurationIsWhatWasWrittenFirstSampleToLast) {
  const fs::path dir = session_test_dir("undeclared_duration");
  {
    SessionWriter writer(dir, small_rig());  // as the runner's recorder: no duration declared
    const cv::Mat colour(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
    for (int i = 0; i < 5; ++i) writer.add_colour("camera0", 10.0 + 0.1 * i, colour);
    writer.add_skeleton("kinect0", 10.2, skeleton_at(10.2));
    writer.close();
  }
  EXPECT_NEAR(open_session(dir.string()).duration_s, 0.4, 1e-9);  // the manifest once said 0
  fs::remove_all(dir);
}

TEST(Session, AFrameTheDiskCannotTakeIsLeftOutWholeAndTheNextIsWritten) {
  // /dev/full in place of the next image: every write to it fails with ENOSPC, as on a full disk.
  // A full disk once left index rows pointing at 0-byte images.
  const fs::path dir = session_test_dir("disk_full");
  {
    SessionWriterOptions options;
    options.colour_format = "png";
    SessionWriter writer(dir, small_rig(), options);
    const cv::Mat colour(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
    for (int i = 0; i < 3; ++i) writer.add_colour("camera0", 0.1 * i, colour);
    fs::create_symlink("/dev/full", dir / "camera0" / "colour" / "000003.png");
    try {
      writer.add_colour("camera0", 0.3, colour);
      FAIL() << "a write to a full disk went unnoticed";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("000003.png: cannot write"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "camera0" / "colour" / "000003.png"));  // the failed file is gone
    writer.add_colour("camera0", 0.4, colour);                            // space is back
    writer.close();
  }
  const Session session = open_session(dir.string());
  const Stream* stream = session.find("camera0", StreamKind::colour);
  ASSERT_NE(stream, nullptr);
  ASSERT_EQ(stream->frames.size(), 4u);  // 0, 0.1, 0.2 and 0.4; nothing for 0.3
  EXPECT_DOUBLE_EQ(stream->frames.back().timestamp_s, 0.4);
  for (const auto& frame : stream->frames) EXPECT_GT(fs::file_size(frame.file), 0u) << frame.file;
  EXPECT_TRUE(session.issues.empty());
  fs::remove_all(dir);
}

TEST(Session, AnIndexLineTheDiskRefusesIsCutBackAndTheNextFollowsTheLastCompleteLine) {
  // A real write that fails half way, without a mount: RLIMIT_FSIZE (the process's file size
  // limit) set just past the index's end makes the kernel take the first bytes of the next line
  // and refuse the rest (EFBIG; SIGXFSZ ignored), as a disk that fills mid-line does. /dev/full
  // cannot stand in here: the index is a file the writer already holds open. A full disk once
  // left NUL bytes in skeleton.csv: the file was cut back, but the next line was written at the
  // old position, past the new end; replay skipped those lines.
  const fs::path dir = session_test_dir("index_cut");
  const fs::path index = dir / "kinect0" / "skeleton.csv";
  {
    SessionWriter writer(dir, small_rig());
    writer.add_skeleton("kinect0", 0.0, skeleton_at(0.0));
    writer.add_skeleton("kinect0", 0.1, skeleton_at(0.1));
    const auto complete = fs::file_size(index);
    rlimit before{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &before), 0);
    rlimit tight = before;
    tight.rlim_cur = complete + 20;  // 20 bytes of the next line fit, the rest does not
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &tight), 0);
    std::string error;
    try {
      writer.add_skeleton("kinect0", 0.2, skeleton_at(0.2));
    } catch (const FileError& e) {
      error = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &before);  // the disk takes lines again
    std::signal(SIGXFSZ, old_handler);
    EXPECT_NE(error.find("skeleton.csv: cannot write the index line"), std::string::npos) << error;
    EXPECT_EQ(fs::file_size(index), complete);  // cut back to the last complete line
    writer.add_skeleton("kinect0", 0.3, skeleton_at(0.3));
    writer.add_skeleton("kinect0", 0.4, skeleton_at(0.4));
    writer.close();
  }
  std::ifstream in(index, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(bytes.find('\0'), std::string::npos) << "NUL bytes in the index at " << bytes.find('\0');
  const Session session = open_session(dir);
  EXPECT_TRUE(session.issues.empty()) << issues_text(session);
  const Stream* stream = session.find("kinect0", StreamKind::skeleton);
  ASSERT_NE(stream, nullptr);
  std::vector<double> times;
  for (const auto& s : stream->skeletons) times.push_back(s.timestamp_s);
  EXPECT_EQ(times, (std::vector<double>{0.0, 0.1, 0.3, 0.4}));  // nothing for 0.2, nothing lost after
  fs::remove_all(dir);
}

TEST(Session, AManifestTheDiskRefusesAtCloseLeavesThePreviousOneAndNoTemporary) {
  // /dev/full as session.json.tmp: the manifest's rewrite at close fails with ENOSPC, as on a disk
  // that is full when the recording ends. It once threw with a 0-byte session.json.tmp left behind.
  const fs::path dir = session_test_dir("manifest_full");
  const cv::Mat colour(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  {
    SessionWriter writer(dir, small_rig());
    for (int i = 0; i < 3; ++i) writer.add_colour("camera0", 0.1 * i, colour);
    fs::create_symlink("/dev/full", dir / "session.json.tmp");
    try {
      writer.close();
      FAIL() << "a manifest the disk refused went unnoticed";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("session.json: cannot write"), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "session.json.tmp")));
  const Session session = open_session(dir);  // the manifest written when the stream appeared
  EXPECT_TRUE(session.issues.empty()) << issues_text(session);
  const Stream* stream = session.find("camera0", StreamKind::colour);
  ASSERT_NE(stream, nullptr);
  EXPECT_EQ(stream->frames.size(), 3u);
  fs::remove_all(dir);
}

TEST(Session, CutOffLastLineAndLastImageAreSkippedAndNamed) {
  const fs::path dir = write_small_session("cutoff");
  {
    std::ofstream index(dir / "camera0/colour.csv", std::ios::app);
    index << "5,0.5,colour/0000";  // a write cut off mid-line
  }
  {
    // The last depth image cut off: keep only its first 100 bytes.
    const fs::path last = dir / "kinect0/depth/000004.png";
    std::ifstream in(last, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    in.close();
    std::ofstream(last, std::ios::binary | std::ios::trunc) << bytes.substr(0, 100);
  }
  const Session session = open_session(dir);
  EXPECT_EQ(session.find("camera0", StreamKind::colour)->frames.size(), 5u);
  EXPECT_TRUE(has_issue(session, "colour.csv:7: cut-off last line")) << issues_text(session);
  EXPECT_EQ(session.find("kinect0", StreamKind::depth)->frames.size(), 4u);
  EXPECT_TRUE(has_issue(session, "000004.png: last image does not decode")) << issues_text(session);
  fs::remove_all(dir);
}

TEST(Session, BackwardTimestampsAreSkippedWithTheirLine) {
  const fs::path dir = write_small_session("backwards");
  {
    std::ofstream log(dir / "results/getArmAngle.csv", std::ios::app);
    log << "0.2,9,9,9,9\n0.6,5,5,5,5\n";
  }
  const Session session = open_session(dir);
  const Stream* log = session.find_log("results/getArmAngle");
  ASSERT_EQ(log->rows.size(), 6u);  // the backward row (line 7) dropped, the next one kept
  EXPECT_DOUBLE_EQ(log->rows.back().timestamp_s, 0.6);
  EXPECT_TRUE(has_issue(session, "getArmAngle.csv:7: timestamp 0.2 s goes backwards"))
      << issues_text(session);
  fs::remove_all(dir);
}

TEST(Session, MissingStreamIsSkippedOthersReplay) {
  const fs::path dir = write_small_session("missing");
  fs::remove(dir / "kinect0/skeleton.csv");
  const Session session = open_session(dir);
  EXPECT_EQ(session.find("kinect0", StreamKind::skeleton), nullptr);
  EXPECT_NE(session.find("camera0", StreamKind::colour), nullptr);
  EXPECT_TRUE(has_issue(session, "skeleton.csv: missing stream kinect0/skeleton")) << issues_text(session);
  SessionReadOptions strict;
  strict.require_all_streams = true;
  EXPECT_THROW(open_session(dir, strict), FileError);
  fs::remove_all(dir);
}

TEST(Session, CutOffWavReadsTheCompleteFrames) {
  const fs::path dir = write_small_session("wav");
  const fs::path wav = dir / "kinect0/audio.wav";
  fs::resize_file(wav, 44 + 4 * 2 * 1000 + 3);  // 1000 whole frames and a partial one
  const Session session = open_session(dir);
  const Stream* audio = session.find("kinect0", StreamKind::audio);
  ASSERT_NE(audio, nullptr);
  EXPECT_EQ(audio->audio->frames, 1000);
  EXPECT_TRUE(has_issue(session, "audio.wav: header declares 64000 data bytes")) << issues_text(session);
  EXPECT_EQ(read_audio(*audio->audio).samples.rows, 1000);
  fs::remove_all(dir);
}

// A WAV built byte by byte (the oracle: the bytes, not a writer): WAVE_FORMAT_EXTENSIBLE with
// int24 samples, an odd-sized chunk (padded) before the data, and a data size of 0 as a streaming
// writer leaves it. Both readers, the session's and the audio module's, read the same samples.
TEST(SessionWav, BlocksReadOnDemandAreTheWholeFileInPiecesAndCutAtItsEnd) {
  const fs::path dir = session_test_dir("wav_blocks");
  fs::create_directories(dir);
  const fs::path path = dir / "four.wav";
  cv::Mat samples(1000, 4, CV_32F);
  cv::RNG(3).fill(samples, cv::RNG::UNIFORM, -0.9, 0.9);
  {
    WavWriter writer(path, 16000, 4);
    writer.append(samples);
  }
  const cv::Mat whole = read_wav(path);
  WavBlockReader reader(path);
  ASSERT_EQ(reader.info().frames, 1000);
  cv::Mat pieces;
  for (std::int64_t first = 0; first < 1000; first += 300) {  // 300, 300, 300, then the last 100
    const cv::Mat block = reader.read(first, 300);
    EXPECT_EQ(block.rows, first + 300 <= 1000 ? 300 : 100);
    pieces.push_back(block);
  }
  EXPECT_EQ(cv::norm(pieces, whole, cv::NORM_INF), 0.0);
  EXPECT_EQ(reader.read(2000, 10).rows, 0);  // past the end: nothing, no throw
  EXPECT_EQ(cv::norm(reader.read(10, 5), whole.rowRange(10, 15), cv::NORM_INF), 0.0);  // going back works
  fs::remove_all(dir);
}

TEST(SessionWav, BothReadersReadAnExtensibleInt24FileWithAnOpenEndedDataChunk) {
  auto put16 = [](std::string& b, int v) { b += char(v & 0xFF), b += char((v >> 8) & 0xFF); };
  auto put32 = [&](std::string& b, uint32_t v) { put16(b, int(v & 0xFFFF)), put16(b, int(v >> 16)); };
  std::string b = "RIFF";
  put32(b, 0);  // the RIFF size is not read
  b += "WAVE";
  b += "LIST";
  put32(b, 3);
  b += std::string("abc") + '\0';  // odd size, one pad byte
  b += "fmt ";
  put32(b, 40);
  put16(b, 0xFFFE), put16(b, 2), put32(b, 16000), put32(b, 16000 * 6), put16(b, 6), put16(b, 24);
  put16(b, 22), put16(b, 24), put32(b, 3);  // cbSize, valid bits, channel mask
  put16(b, 1);                              // sub-format GUID: PCM
  b += std::string(14, '\x01');
  b += "data";
  put32(b, 0);                                                                        // open-ended
  const std::vector<int32_t> values = {8388607, -8388608, 1, -1, 4194304, -4194304};  // 3 frames x 2
  for (int32_t v : values) b += char(v & 0xFF), b += char((v >> 8) & 0xFF), b += char((v >> 16) & 0xFF);
  b += char(7);  // a partial frame at the end
  const fs::path path = fs::temp_directory_path() / ("rigsense_wav24_" + std::to_string(::getpid()) + ".wav");
  std::ofstream(path, std::ios::binary) << b;

  const rigsense::world::WavInfo info = read_wav_info(path);
  EXPECT_EQ(info.channels, 2);
  EXPECT_EQ(info.sample_rate_hz, 16000);
  EXPECT_EQ(info.bits_per_sample, 24);
  EXPECT_FALSE(info.is_float);
  EXPECT_EQ(info.frames, 3);
  const cv::Mat session_samples = read_wav(path);
  const rigsense::audio::AudioClip clip = rigsense::audio::read_wav(path.string());
  fs::remove(path);
  ASSERT_EQ(session_samples.rows, 3);
  ASSERT_EQ(clip.samples.size(), 6u);
  EXPECT_EQ(clip.channels, 2);
  for (size_t i = 0; i < values.size(); ++i) {
    const float expected = float(values[i]) / 8388608.0f;
    EXPECT_EQ(clip.samples[i], expected) << i;
    EXPECT_EQ(session_samples.at<float>(int(i / 2), int(i % 2)), expected) << i;
  }
}

TEST(Session, UnknownVersionNamesFileAndLine) {
  const fs::path dir = write_small_session("version");
  std::ifstream in(dir / "session.json");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const auto at = text.find("\"version\": 1");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 12, "\"version\": 7");
  std::ofstream(dir / "session.json", std::ios::trunc) << text;
  try {
    open_session(dir);
    FAIL() << "accepted version 7";
  } catch (const FileError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("session.json:"), std::string::npos) << message;
    EXPECT_NE(message.find("unknown version 7"), std::string::npos) << message;
  }
  EXPECT_THROW(open_session(dir / "nothing_here"), FileError);
  text.replace(at, 12, "\"version\": 1e309");  // a number out of range is not a parse_error
  std::ofstream(dir / "session.json", std::ios::trunc) << text;
  try {
    open_session(dir);
    FAIL() << "accepted version 1e309";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
