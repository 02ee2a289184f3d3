// Keywords from a dictionary on speech made at test time with espeak-ng (+ sox to 16 kHz mono):
// the dictionary phrases are found in order with their ids, nothing in sentences outside it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "rigsense/audio/audio_clip.hpp"
#include "rigsense/audio/keyword_recognizer.hpp"

namespace rigsense::audio {
namespace {
namespace fs = std::filesystem;

bool have_tool(const std::string& name) {
  return std::system(("command -v " + name + " > /dev/null 2>&1").c_str()) == 0;
}

class Keywords : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!keyword_recognition_available()) GTEST_SKIP() << "rigsense was built without pocketsphinx";
    if (!fs::exists("/usr/share/pocketsphinx/model/en-us/en-us"))
      GTEST_SKIP() << "pocketsphinx-en-us model absent under /usr/share/pocketsphinx/model/en-us";
    if (!have_tool("espeak-ng") || !have_tool("sox")) GTEST_SKIP() << "espeak-ng or sox not installed";
    folder_ = fs::temp_directory_path() / ("rigsense_kws_test_" + std::to_string(::getpid()));
    fs::create_directories(folder_);
    dictionary_ = folder_ / "commands.txt";
    std::ofstream(dictionary_) << "# speech_ID: phrase /threshold/\n"
                                  "greet: hello robot\n"
                                  "left: turn left /1e-10/\n"
                                  "halt: stop right now\n";
  }
  void TearDown() override {
    std::error_code ignored;
    if (!folder_.empty()) fs::remove_all(folder_, ignored);
  }
  AudioClip speak(const std::string& name, const std::string& text) {
    const fs::path raw = folder_ / (name + "_22k.wav"), wav = folder_ / (name + ".wav");
    const std::string command = "espeak-ng -w '" + raw.string() + "' \"" + text +
                                "\" > /dev/null 2>&1 && sox -R '" + raw.string() + "' -r 16000 -c 1 -b 16 '" +
                                wav.string() + "' > /dev/null 2>&1";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return read_wav(wav.string());
  }
  fs::path folder_, dictionary_;
};

TEST_F(Keywords, DictionaryPhrasesFoundInOrderWithIdsAndTimes) {
  KeywordRecognizer recognizer(dictionary_.string());
  ASSERT_EQ(recognizer.phrases().size(), 3u);
  EXPECT_EQ(recognizer.phrases()[0].id, "greet");
  const AudioClip clip = speak("positive", "hello robot. please turn left. then stop right now.");
  // A phrase right at the start of the audio too (the recogniser pads it with silence).
  const AudioClip first = speak("first", "turn left. hello robot.");
  const auto first_hits = recognizer.recognize(first.samples.data(), first.frames(), first.sample_rate_hz);
  ASSERT_EQ(first_hits.size(), 2u);
  EXPECT_EQ(first_hits[0].id, "left");
  EXPECT_EQ(first_hits[1].id, "greet");
  const auto hits = recognizer.recognize(clip.samples.data(), clip.frames(), clip.sample_rate_hz);
  ASSERT_EQ(hits.size(), 3u);
  EXPECT_EQ(hits[0].phrase, "hello robot");
  EXPECT_EQ(hits[0].id, "greet");
  EXPECT_EQ(hits[1].id, "left");
  EXPECT_EQ(hits[2].id, "halt");
  for (size_t i = 0; i < hits.size(); ++i) {
    EXPECT_LT(hits[i].start_s, hits[i].end_s);
    EXPECT_GE(hits[i].start_s, 0.0);
    EXPECT_LE(hits[i].end_s, clip.duration_s() + 0.05);
    if (i > 0) {
      EXPECT_GE(hits[i].start_s, hits[i - 1].end_s - 0.05);
    }
  }
  // A second call on the same recogniser gives the same times (they count from its own audio).
  const auto again = recognizer.recognize(clip.samples.data(), clip.frames(), clip.sample_rate_hz);
  ASSERT_EQ(again.size(), 3u);
  EXPECT_NEAR(again[1].start_s, hits[1].start_s, 0.02);
}

TEST_F(Keywords, SentencesOutsideTheDictionaryGiveNothing) {
  KeywordRecognizer recognizer(dictionary_.string());
  // Ten sentences, some with words of the dictionary ("turn right", "please") or close sounds.
  for (const std::string text :
       {"the quick brown fox jumps over the lazy dog.", "what a lovely day it is today.",
        "I would like a cup of tea please.", "good morning. move forward. turn right.",
        "my favourite colour is blue.", "can you help me with my homework.", "the cat sat on the mat.",
        "we are going to the park tomorrow.", "please pass the salt.", "it is time for lunch."}) {
    const AudioClip clip = speak("negative", text);
    const auto hits = recognizer.recognize(clip.samples.data(), clip.frames(), clip.sample_rate_hz);
    EXPECT_TRUE(hits.empty()) << text << ": found '" << hits.front().phrase << "'";
  }
}

TEST_F(Keywords, BadInputIsReported) {
  KeywordRecognizer recognizer(dictionary_.string());
  std::vector<float> samples(16000, 0.f);
  EXPECT_THROW(recognizer.recognize(samples.data(), samples.size(), 44100), InvalidArgument);
  samples[7] = std::nanf("");
  EXPECT_THROW(recognizer.recognize(samples.data(), samples.size(), 16000), InvalidArgument);
  const fs::path unknown = folder_ / "unknown.txt";
  std::ofstream(unknown) << "hello zxqvbnrobot\n";
  EXPECT_THROW(KeywordRecognizer{unknown.string()}, InvalidArgument);
  const fs::path broken = folder_ / "broken.txt";
  std::ofstream(broken) << "hello robot /1e-20\n";
  EXPECT_THROW(KeywordRecognizer{broken.string()}, FileError);
  EXPECT_THROW(KeywordRecognizer{(folder_ / "missing.txt").string()}, FileError);
}

TEST(KeywordDictionary, ParsesIdsThresholdsAndComments) {
  const fs::path path = fs::temp_directory_path() / ("rigsense_dict_" + std::to_string(::getpid()) + ".txt");
  std::ofstream(path) << "# comment\n\n  Hello Robot  /1e-15/\nS7: good morning\n";
  const auto phrases = read_keyword_dictionary(path.string(), 1e-20);
  fs::remove(path);
  ASSERT_EQ(phrases.size(), 2u);
  EXPECT_EQ(phrases[0].phrase, "hello robot");
  EXPECT_EQ(phrases[0].id, "hello robot");
  EXPECT_DOUBLE_EQ(phrases[0].threshold, 1e-15);
  EXPECT_EQ(phrases[1].id, "S7");
  EXPECT_EQ(phrases[1].phrase, "good morning");
  EXPECT_DOUBLE_EQ(phrases[1].threshold, 1e-20);
}

}  // namespace
}  // namespace rigsense::audio

namespace rigsense::audio {
namespace {

TEST_F(Keywords, JsgfGrammarGivesTheUtteranceHypothesis) {
  const fs::path grammar = folder_ / "commands.gram";
  std::ofstream(grammar) << "#JSGF V1.0;\ngrammar commands;\n"
                            "public <cmd> = [please] ( hello robot | turn left | turn right | stop now );\n";
  KeywordRecognizer recognizer(grammar.string());
  EXPECT_EQ(recognizer.mode(), "jsgf");
  const AudioClip clip = speak("grammar", "please turn right");
  const auto hits = recognizer.recognize(clip.samples.data(), clip.frames(), clip.sample_rate_hz);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].phrase, "please turn right");
  EXPECT_LT(hits[0].start_s, hits[0].end_s);
}

}  // namespace
}  // namespace rigsense::audio
