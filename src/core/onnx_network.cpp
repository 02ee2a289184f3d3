#include "rigsense/core/onnx_network.hpp"

#include <cstdlib>
#include <filesystem>

#include "rigsense/core/errors.hpp"

namespace rigsense {

cv::dnn::Net load_onnx_network(const std::string& path, const std::string& what, const std::string& hint) {
  if (!std::filesystem::is_regular_file(path))
    throw FileError(what + " " + path + ": not found (" + hint + ")");
  try {
    cv::dnn::Net net = cv::dnn::readNetFromONNX(path);
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    return net;
  } catch (const cv::Exception& e) {
    throw FileError(what + " " + path + ": OpenCV dnn cannot read it: " + e.what());
  }
}

std::string fetched_model_dir(const char* env_variable, const std::string& folder, const std::string& what,
                              const std::string& hint) {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv(env_variable); env && *env) {
    if (!fs::is_directory(env)) throw FileError(std::string(env_variable) + "=" + env + ": not a folder");
    return env;
  }
  // This file is src/core/onnx_network.cpp of the source tree.
  const fs::path dir = fs::path(__FILE__).parent_path().parent_path().parent_path() / "models" / folder;
  if (fs::is_directory(dir)) return dir.string();
  throw FileError(what + " " + dir.string() + ": not found (" + hint + ")");
}

}  // namespace rigsense
