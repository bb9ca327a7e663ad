#pragma once
// numpy <-> C++ conversions with argument checking. Every check raises TypeError (wrong kind of object
// or dtype) or ValueError (wrong shape, non-finite values) naming the Python argument.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "stereorig/camera/camera_model.h"

namespace stereorig::py_bindings {

namespace py = pybind11;
using DoubleArray = py::array_t<double, py::array::c_style>;

// "(480, 640, 3)", "(5,)": an array's shape for error messages.
std::string ShapeOf(const py::array& a);

// (N, k) points or one (k,) point, any real dtype, as a C-contiguous float64 array (copied when it is not
// one already). `single` tells whether a (k,) vector was given, so results can keep that shape.
DoubleArray AsPoints(py::handle obj, const char* name, int k, bool* single = nullptr);
// A (rows, cols) real matrix as Eigen, finite.
Eigen::MatrixXd AsMatrix(py::handle obj, const char* name, int rows, int cols);
Eigen::Matrix3d AsMatrix3(py::handle obj, const char* name);
// 3x3 or 3x4 (a 3x3 gets a zero 4th column).
Matrix34d AsProjection(py::handle obj, const char* name);
// A sequence of real numbers.
std::vector<double> AsVector(py::handle obj, const char* name);
// Exactly 3 real numbers in any 1-D-like shape ((3,), (3, 1), (1, 3)).
Eigen::Vector3d AsVector3(py::handle obj, const char* name);
// (width, height) with positive ints.
cv::Size AsSize(py::handle obj, const char* name);

// What an image argument may hold: a set of element types and a set of channel counts.
enum ImageDepths : unsigned { kImageU8 = 1u << 0, kImageU16 = 1u << 1, kImageF32 = 1u << 2 };
struct ImageSpec {
  unsigned depths = kImageU8 | kImageU16 | kImageF32;
  unsigned channels = (1u << 1) | (1u << 3) | (1u << 4);  // bit c set: c channels allowed
};
constexpr unsigned kOneChannel = 1u << 1;

// An (H, W) or (H, W, C) image as a cv::Mat header over the numpy buffer (no copy) when each row is
// contiguous; other layouts and non-native byte orders are copied first. The one conversion of every image
// argument: None or a non-array is a TypeError, a dtype outside spec.depths a TypeError, a shape outside
// spec.channels or an empty image a ValueError, each naming the argument.
// The returned Mat borrows the memory of `keep_alive`, which the caller must hold while it is used.
cv::Mat AsImage(py::handle obj, const char* name, py::object* keep_alive, ImageSpec spec = {});
// Eigen matrices and vectors as new float64 numpy arrays (copies: Eigen results are temporaries).
py::array_t<double> ToNumpy(const Eigen::MatrixXd& m);
py::array_t<double> ToNumpyVector(const Eigen::VectorXd& v);
// Hands a Mat's buffer to numpy without copying (the array owns a reference to the Mat's data).
py::array ToArray(const cv::Mat& mat);

// A new (n, k) float64 array, or (k,) when single.
DoubleArray NewPoints(std::size_t n, int k, bool single);

// The shared shape of every per-point call: `obj` as (N, k_in) points (or one (k_in,) point), then
// fn(const double* in, std::size_t n, double* out) run without the GIL into a new (N, k_out) array
// (or (k_out,) for one point).
template <typename F>
DoubleArray MapPoints(py::handle obj, const char* name, int k_in, int k_out, F&& fn) {
  bool single;
  DoubleArray in = AsPoints(obj, name, k_in, &single);
  const std::size_t n = single ? 1 : static_cast<std::size_t>(in.shape(0));
  DoubleArray out = NewPoints(n, k_out, single);
  {
    py::gil_scoped_release release;
    fn(in.data(), n, out.mutable_data());
  }
  return out;
}

}  // namespace stereorig::py_bindings
