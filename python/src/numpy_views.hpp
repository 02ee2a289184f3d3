#pragma once
// numpy <-> OpenCV without copies where the layout allows:
//  - mat_view(): a cv::Mat header over a C-contiguous numpy array (the array must outlive it), or
//    an owning copy of a view with strides;
//  - to_numpy(): a numpy array that owns a cv::Mat (its buffer is handed over, not copied).
// Bad dtypes and shapes raise ValueError naming the argument.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <initializer_list>
#include <opencv2/core.hpp>
#include <string>

#include "rigsense/core/errors.hpp"

namespace rigsense::python {
namespace py = pybind11;

/// numpy's own equivalence, not identity: an array that went through pickle, a copy or another
/// process carries an equal but distinct dtype object, and a non-native byte order is refused.
template <typename Element>
bool dtype_is(const py::dtype& dtype) {
  return py::detail::npy_api::get().PyArray_EquivTypes_(dtype.ptr(), py::dtype::of<Element>().ptr());
}

inline int cv_depth_of(const py::dtype& dtype) {
  if (dtype_is<uint8_t>(dtype)) return CV_8U;
  if (dtype_is<int8_t>(dtype)) return CV_8S;
  if (dtype_is<uint16_t>(dtype)) return CV_16U;
  if (dtype_is<int16_t>(dtype)) return CV_16S;
  if (dtype_is<int32_t>(dtype)) return CV_32S;
  if (dtype_is<float>(dtype)) return CV_32F;
  if (dtype_is<double>(dtype)) return CV_64F;
  return -1;
}

inline std::string depth_name(int depth) {
  switch (depth) {
    case CV_8U:
      return "uint8";
    case CV_8S:
      return "int8";
    case CV_16U:
      return "uint16";
    case CV_16S:
      return "int16";
    case CV_32S:
      return "int32";
    case CV_32F:
      return "float32";
    case CV_64F:
      return "float64";
    default:
      return "unsupported";
  }
}

/// A cv::Mat over `array` (H, W) or (H, W, C), no copy when it is C-contiguous. A view with
/// strides (a crop, a step, rgb[:, :, ::-1]) is copied into a Mat that owns its pixels, as the
/// bindings of point arrays convert theirs: kernels and OpenCV then see a plain image, and no
/// caller has to write numpy.ascontiguousarray. `allowed` lists the accepted OpenCV depths
/// (CV_8U, ...); `channels` the accepted channel counts (empty: any up to 4). Call it with the GIL.
inline cv::Mat mat_view(const py::array& array, const char* argument, std::initializer_list<int> allowed,
                        std::initializer_list<int> channels = {}) {
  const int depth = cv_depth_of(array.dtype());
  bool depth_ok = false;
  std::string allowed_names;
  for (int d : allowed) {
    depth_ok = depth_ok || d == depth;
    allowed_names += (allowed_names.empty() ? "" : " or ") + depth_name(d);
  }
  require(depth_ok, argument, "must have dtype ", allowed_names, ", got ",
          std::string(py::str(array.dtype())));
  require(array.ndim() == 2 || array.ndim() == 3, argument,
          "must be a 2-D (H, W) or 3-D (H, W, C) array, got ", array.ndim(), " dimensions");
  require(array.size() > 0, argument, "is empty");
  const int rows = int(array.shape(0)), cols = int(array.shape(1));
  const int n_channels = array.ndim() == 3 ? int(array.shape(2)) : 1;
  bool channels_ok = channels.size() == 0 ? (n_channels >= 1 && n_channels <= 4) : false;
  for (int c : channels) channels_ok = channels_ok || c == n_channels;
  require(channels_ok, argument, "has an unsupported channel count ", n_channels);
  const int type = CV_MAKETYPE(depth, n_channels);
  if (!(array.flags() & py::array::c_style)) {
    const py::array contiguous = py::array::ensure(array, py::array::c_style);
    require(bool(contiguous), argument, "could not be copied into a C-contiguous array");
    return cv::Mat(rows, cols, type, const_cast<void*>(contiguous.data())).clone();
  }
  return cv::Mat(rows, cols, type, const_cast<void*>(array.data()));
}

/// A numpy array owning `mat` (moved onto the heap; the buffer is shared, not copied).
/// Single-channel mats become (H, W), multi-channel (H, W, C).
template <typename Element>
py::array_t<Element> to_numpy(cv::Mat mat) {
  RIGSENSE_ASSERT(mat.isContinuous());
  auto* owner = new cv::Mat(std::move(mat));
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
  std::vector<py::ssize_t> shape{owner->rows, owner->cols};
  if (owner->channels() > 1) shape.push_back(owner->channels());
  return py::array_t<Element>(shape, reinterpret_cast<Element*>(owner->data), free_when_done);
}

}  // namespace rigsense::python
