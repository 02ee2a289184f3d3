// The keyword dictionary format of keyword_recognizer.hpp: "[ID:] phrase words [/threshold/]".
#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "rigsense/audio/keyword_recognizer.hpp"

namespace rigsense::audio {
namespace {
std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}
}  // namespace

std::vector<KeywordPhrase> read_keyword_dictionary(const std::string& path, double default_threshold) {
  std::ifstream in(path);
  if (!in) throw FileError("keyword dictionary: " + path + ": cannot open");
  std::vector<KeywordPhrase> phrases;
  std::string line;
  int number = 0;
  const auto fail = [&](const std::string& why) {
    throw FileError("keyword dictionary: " + path + ":" + std::to_string(number) + ": " + why);
  };
  while (std::getline(in, line)) {
    ++number;
    std::string text = trim(line);
    if (text.empty() || text[0] == '#') continue;
    KeywordPhrase phrase;
    phrase.threshold = default_threshold;
    const auto slash = text.find('/');
    if (slash != std::string::npos) {
      const auto close = text.find('/', slash + 1);
      if (close == std::string::npos) fail("threshold '/.../' is not closed");
      try {
        size_t used = 0;
        const std::string value = trim(text.substr(slash + 1, close - slash - 1));
        phrase.threshold = std::stod(value, &used);
        if (used != value.size()) throw std::invalid_argument(value);
      } catch (const std::exception&) {
        fail("threshold is not a number");
      }
      if (!(phrase.threshold > 0 && phrase.threshold <= 1)) fail("threshold must be in (0, 1]");
      if (!trim(text.substr(close + 1)).empty()) fail("text after the threshold");
      text = trim(text.substr(0, slash));
    }
    const auto colon = text.find(':');
    if (colon != std::string::npos) {
      phrase.id = trim(text.substr(0, colon));
      text = trim(text.substr(colon + 1));
      if (phrase.id.empty()) fail("empty id before ':'");
    }
    std::istringstream words(text);
    std::string word, joined;
    while (words >> word) joined += (joined.empty() ? "" : " ") + word;
    std::transform(joined.begin(), joined.end(), joined.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (joined.empty()) fail("no phrase");
    phrase.phrase = joined;
    if (phrase.id.empty()) phrase.id = joined;
    phrases.push_back(phrase);
  }
  if (phrases.empty()) throw FileError("keyword dictionary: " + path + ": no phrases");
  return phrases;
}

}  // namespace rigsense::audio
