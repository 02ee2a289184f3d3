#pragma once
// Loading an ONNX network for OpenCV dnn with one error path for every model of the library.
#include <string>

#include <opencv2/dnn.hpp>

namespace rigsense {

/// cv::dnn's ONNX reader on `path`, on OpenCV's own backend and the CPU. Throws FileError naming
/// `what`, the path and `hint` (how to get the file) when it is missing or OpenCV cannot read it.
cv::dnn::Net load_onnx_network(const std::string& path, const std::string& what, const std::string& hint);

/// The folder of a fetched model: $`env_variable` when set (FileError when it is not a folder),
/// else models/`folder` of the source tree this library was built from; FileError "`what` DIR: not
/// found (`hint`)" when that is missing.
std::string fetched_model_dir(const char* env_variable, const std::string& folder, const std::string& what,
                              const std::string& hint);

}  // namespace rigsense
