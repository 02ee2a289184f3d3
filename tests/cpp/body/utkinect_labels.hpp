#pragma once
// segments.csv of UTKinect-Action3D (subject,episode,action,start_frame,end_frame) for the tests.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace rigsense::body::utk {

struct Segment {
  int subject, episode;
  std::string action;
  double start_frame, end_frame;  ///< NaN where the label is missing (s10 e02 carry)
};

inline std::vector<Segment> read_segments(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<Segment> out;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    Segment s;
    std::string value;
    std::getline(fields, value, ','), s.subject = std::stoi(value);
    std::getline(fields, value, ','), s.episode = std::stoi(value);
    std::getline(fields, s.action, ',');
    std::getline(fields, value, ','), s.start_frame = value == "NaN" ? std::nan("") : std::stod(value);
    std::getline(fields, value, ','), s.end_frame = value == "NaN" ? std::nan("") : std::stod(value);
    out.push_back(s);
  }
  return out;
}

inline std::string episode_file(int subject, int episode) {
  char name[64];
  std::snprintf(name, sizeof name, "joints/joints_s%02d_e%02d.txt", subject, episode);
  return name;
}

}  // namespace rigsense::body::utk
