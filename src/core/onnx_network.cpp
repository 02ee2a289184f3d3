#include "rigsense/core/onnx_network.hpp"

#include <cstdlib>
#include <filesystem>

#include "rigsense/core/errors.hpp"
#include "rigsense/core/model_files.hpp"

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
  return find_model(env_variable, folder, true, what, hint);
}

}  // namespace rigsense
