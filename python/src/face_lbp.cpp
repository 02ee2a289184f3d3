// rigsense._face_lbp: LBP codes and histograms, chi-square / intersection, SVM and kNN classifiers,
// the face recogniser (include/rigsense/face/{lbp,lbp_histogram,svm_classifier,knn_classifier,
// face_recognizer}.hpp). Re-exported by rigsense.face.
#include <pybind11/stl.h>

#include "lbp_classifier_bindings.hpp"
#include "lbp_kernel_bindings.hpp"
#include "lbp_recognizer_bindings.hpp"
#include "module_common.hpp"

PYBIND11_MODULE(_face_lbp, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense LBP recognition: LBP codes and histograms, SVM / kNN classifiers, face recogniser";
  rigsense::python::register_lbp_kernels(m);
  rigsense::python::register_lbp_classifiers(m);
  rigsense::python::register_lbp_recognizer(m);
}
