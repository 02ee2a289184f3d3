// MFCCs (exact properties of the definition) and speaker identification on synthetic voices
// (tests/support/synthetic_voice.hpp: pulses at the speaker's pitch through its formants).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "rigsense/audio/mfcc.hpp"
#include "rigsense/audio/speaker_recognizer.hpp"
#include "synthetic_voice.hpp"

namespace rigsense::audio {
namespace {

constexpr double kRate = 16000;

using Voice = rigsense::testing::SyntheticVoice;

std::vector<float> speak(const Voice& voice, double seconds, unsigned seed) {
  return rigsense::testing::synthetic_speech(voice, seconds, seed, kRate);
}

const Voice kLow{110, {700, 1100, 2500}};
const Voice kHigh{230, {400, 2200, 3000}};
const Voice kMiddle{160, {550, 1700, 2600}};

TEST(Mfcc, FrameCountAndGainOnlyMovesTheZerothCoefficient) {
  const auto a = speak(kLow, 0.5, 1);
  MfccOptions o;
  const cv::Mat c = mfcc(a.data(), a.size(), o);
  EXPECT_EQ(c.rows, 1 + int((a.size() - 400) / 160));
  EXPECT_EQ(c.cols, 13);
  // x -> g x shifts every log band energy by 2 ln g: the orthonormal DCT puts all of it in c_0,
  // sqrt(M) 2 ln g, and none in c_1.. (exact while no band is at the 1e-10 floor).
  std::vector<float> louder(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) louder[i] = 2.0f * a[i];
  const cv::Mat d = mfcc(louder.data(), louder.size(), o);
  for (int t = 0; t < c.rows; t += 7) {
    EXPECT_NEAR(d.at<double>(t, 0) - c.at<double>(t, 0), std::sqrt(26.0) * 2 * std::log(2.0), 1e-9);
    for (int n = 1; n < 13; ++n) EXPECT_NEAR(d.at<double>(t, n), c.at<double>(t, n), 1e-9);
  }
  EXPECT_EQ(mfcc(a.data(), 399, o).rows, 0);
}

TEST(Mfcc, FilterBankIsTrianglesOnTheMelScale) {
  MfccOptions o;
  const cv::Mat bank = mel_filter_bank(o);
  ASSERT_EQ(bank.rows, 26);
  ASSERT_EQ(bank.cols, 257);
  // Each filter peaks (<= 1) at its centre and neighbouring filters sum to 1 between centres.
  for (int k = 40; k < 200; ++k) {
    double sum = 0;
    for (int m = 0; m < 26; ++m) sum += bank.at<double>(m, k);
    EXPECT_NEAR(sum, 1.0, 1e-9) << "bin " << k;
  }
  EXPECT_NEAR(hz_to_mel(mel_to_hz(1234.5)), 1234.5, 1e-9);
  EXPECT_NEAR(hz_to_mel(1000), 999.99, 0.01);  // the HTK scale: 1000 Hz is ~1000 mel
}

TEST(Mfcc, BadOptionsAreNamed) {
  MfccOptions o;
  o.coefficients = 40;
  EXPECT_THROW(o.check(), InvalidArgument);
  o = {};
  o.fft_size = 256;  // shorter than a 400-sample frame
  EXPECT_THROW(o.check(), InvalidArgument);
}

TEST(SpeakerRecognizer, TellsThreeSyntheticVoicesApartOnUnseenUtterances) {
  std::vector<std::vector<float>> utterances;
  std::vector<int> labels;
  const std::vector<std::pair<int, Voice>> speakers = {{7, kLow}, {8, kHigh}, {9, kMiddle}};
  for (const auto& [label, voice] : speakers) {
    for (unsigned k = 0; k < 3; ++k) {
      utterances.push_back(speak(voice, 1.0, 100 * unsigned(label) + k));
      labels.push_back(label);
    }
  }
  SpeakerRecognizer recognizer;
  recognizer.train(utterances, labels, kRate);
  ASSERT_EQ(recognizer.classes(), (std::vector<int>{7, 8, 9}));
  for (const auto& [label, voice] : speakers) {
    for (unsigned k = 10; k < 13; ++k) {
      const auto test = speak(voice, 0.6, 100 * unsigned(label) + k);
      const SpeakerRecognition r = recognizer.recognize(test.data(), test.size(), kRate);
      ASSERT_TRUE(r.success);
      EXPECT_EQ(r.label, label);
      EXPECT_GT(r.probability, 0.5);
      EXPECT_LE(r.probability, 1.0);
      EXPECT_EQ(r.log_likelihoods.size(), 3u);
    }
  }
  // Saved and loaded: the same decision and likelihoods.
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "voices.yml").string();
  recognizer.save(path);
  const SpeakerRecognizer loaded = SpeakerRecognizer::load(path);
  const auto test = speak(kHigh, 0.6, 4242);
  const SpeakerRecognition a = recognizer.recognize(test.data(), test.size(), kRate);
  const SpeakerRecognition b = loaded.recognize(test.data(), test.size(), kRate);
  EXPECT_EQ(a.label, b.label);
  for (std::size_t s = 0; s < 3; ++s) EXPECT_NEAR(a.log_likelihoods[s], b.log_likelihoods[s], 1e-6);
}

TEST(SpeakerRecognizer, SilenceAndBadInputGiveNoDecisionOrANamedError) {
  SpeakerRecognizer recognizer;
  // 1 s is about 98 voiced frames: too few for 16 components (10 frames each), and said so.
  const std::vector<std::vector<float>> short_ones = {speak(kLow, 1.0, 1), speak(kHigh, 1.0, 2)};
  try {
    recognizer.train(short_ones, {1, 2}, kRate);
    ADD_FAILURE() << "trained 16 components on 1 s";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("too few for 16 components"), std::string::npos) << e.what();
  }
  const std::vector<std::vector<float>> utterances = {speak(kLow, 2.0, 1), speak(kHigh, 2.0, 2)};
  EXPECT_THROW(recognizer.train(utterances, {1}, kRate), InvalidArgument);
  EXPECT_THROW(recognizer.train(utterances, {1, 1}, kRate), InvalidArgument);  // one speaker
  EXPECT_THROW(recognizer.train(utterances, {1, 2}, 8000), InvalidArgument);   // not the options' rate
  recognizer.train(utterances, {1, 2}, kRate);
  const std::vector<float> silence(16000, 0.0f);
  EXPECT_FALSE(recognizer.recognize(silence.data(), silence.size(), kRate).success);
  std::vector<float> hiss(16000);
  std::mt19937 rng(3);
  std::normal_distribution<float> tiny(0, 1e-4f);  // -80 dBFS: below min_rms_dbfs
  for (float& v : hiss) v = tiny(rng);
  EXPECT_FALSE(recognizer.recognize(hiss.data(), hiss.size(), kRate).success);
  const auto short_clip = speak(kLow, 0.1, 5);  // fewer than 20 voiced frames
  EXPECT_FALSE(recognizer.recognize(short_clip.data(), short_clip.size(), kRate).success);
  auto bad = speak(kLow, 0.5, 6);
  bad[100] = std::nanf("");
  EXPECT_THROW(recognizer.recognize(bad.data(), bad.size(), kRate), InvalidArgument);
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "not_a_model.yml").string();
  std::ofstream(path) << "%YAML:1.0\nformat: something-else\n";
  EXPECT_THROW(SpeakerRecognizer::load(path), FileError);
  EXPECT_THROW(SpeakerRecognizer::load(path + ".absent"), FileError);
}

}  // namespace
}  // namespace rigsense::audio
