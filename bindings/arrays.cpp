#include "arrays.h"

#include <string>
#include <vector>

namespace stereorig::py_bindings {
std::string ShapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

namespace {

// The object as a numpy array of a real (bool excluded) dtype, else TypeError.
py::array AsRealArray(py::handle obj, const char* name) {
  if (obj.is_none()) throw py::type_error(std::string(name) + ": expected an array of numbers, got None");
  py::array a;
  try {
    a = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) {
    throw py::type_error(std::string(name) + ": expected an array of numbers, got " +
                         std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  }
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error(std::string(name) + ": expected a real numeric dtype, got " + std::string(py::str(a.dtype())));
  }
  return a;
}

void RequireFinite(const double* p, std::size_t n, const char* name) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) throw py::value_error(std::string(name) + ": values must be finite (found NaN or inf)");
  }
}

}  // namespace

DoubleArray AsPoints(py::handle obj, const char* name, int k, bool* single) {
  py::array a = AsRealArray(obj, name);
  const bool is_single = a.ndim() == 1 && a.shape(0) == k;
  if (!(is_single || (a.ndim() == 2 && a.shape(1) == k))) {
    throw py::value_error(std::string(name) + ": expected shape (N, " + std::to_string(k) + ") or (" +
                          std::to_string(k) + ",), got " + ShapeOf(a));
  }
  if (single) *single = is_single;
  return DoubleArray::ensure(a);
}

Eigen::MatrixXd AsMatrix(py::handle obj, const char* name, int rows, int cols) {
  py::array a = AsRealArray(obj, name);
  if (a.ndim() != 2 || a.shape(0) != rows || a.shape(1) != cols) {
    throw py::value_error(std::string(name) + ": expected shape (" + std::to_string(rows) + ", " +
                          std::to_string(cols) + "), got " + ShapeOf(a));
  }
  DoubleArray d = DoubleArray::ensure(a);
  RequireFinite(d.data(), d.size(), name);
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m(r, c) = d.at(r, c);
  return m;
}

Eigen::Matrix3d AsMatrix3(py::handle obj, const char* name) { return AsMatrix(obj, name, 3, 3); }

Matrix34d AsProjection(py::handle obj, const char* name) {
  py::array a = AsRealArray(obj, name);
  Matrix34d P = Matrix34d::Zero();
  if (a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3) {
    P.leftCols<3>() = AsMatrix(a, name, 3, 3);
  } else if (a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 4) {
    P = AsMatrix(a, name, 3, 4);
  } else {
    throw py::value_error(std::string(name) + ": expected shape (3, 3) or (3, 4), got " + ShapeOf(a));
  }
  return P;
}

std::vector<double> AsVector(py::handle obj, const char* name) {
  py::array a = AsRealArray(obj, name);
  if (a.ndim() > 1) {
    py::ssize_t nontrivial = 0;
    for (py::ssize_t i = 0; i < a.ndim(); ++i) nontrivial += a.shape(i) > 1;
    if (nontrivial > 1) throw py::value_error(std::string(name) + ": expected a 1-D sequence, got shape " + ShapeOf(a));
  }
  DoubleArray d = DoubleArray::ensure(a);
  RequireFinite(d.data(), d.size(), name);
  return {d.data(), d.data() + d.size()};
}

Eigen::Vector3d AsVector3(py::handle obj, const char* name) {
  const std::vector<double> v = AsVector(obj, name);
  if (v.size() != 3) throw py::value_error(std::string(name) + ": expected 3 values, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

cv::Size AsSize(py::handle obj, const char* name) {
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj) || py::len(obj) != 2) {
    throw py::type_error(std::string(name) + ": expected (width, height)");
  }
  py::sequence s = py::reinterpret_borrow<py::sequence>(obj);
  int wh[2];
  for (int i = 0; i < 2; ++i) {
    py::handle v = s[i];
    if (!py::isinstance<py::int_>(v) &&
        !(py::isinstance<py::array>(v) && py::array(py::reinterpret_borrow<py::array>(v)).dtype().kind() == 'i')) {
      throw py::type_error(std::string(name) + ": expected (width, height) as integers");
    }
    const long long x = py::cast<long long>(v);
    if (x < 0 || x > (1 << 20)) throw py::value_error(std::string(name) + ": width and height must be in [0, 2^20]");
    wh[i] = static_cast<int>(x);
  }
  return {wh[0], wh[1]};
}

namespace {

std::string Alternatives(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    s += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  }
  return s;
}

std::string DepthNames(unsigned depths) {
  std::vector<std::string> names;
  if (depths & kImageU8) names.push_back("uint8");
  if (depths & kImageU16) names.push_back("uint16");
  if (depths & kImageF32) names.push_back("float32");
  return Alternatives(names);
}

std::string ShapeNames(unsigned channels) {
  std::vector<std::string> names;
  if (channels & kOneChannel) names.push_back("(H, W)");
  for (int c = 1; c <= 4; ++c) {
    if (channels & (1u << c)) names.push_back("(H, W, " + std::to_string(c) + ")");
  }
  return Alternatives(names);
}

}  // namespace

cv::Mat AsImage(py::handle obj, const char* name, py::object* keep_alive, ImageSpec spec) {
  py::array a;
  if (!obj.is_none()) {
    try {
      a = py::array::ensure(obj);
    } catch (const py::error_already_set&) {
    }
  }
  if (!a) {
    throw py::type_error(std::string(name) + ": expected a numpy image of " + DepthNames(spec.depths) + ", got " +
                         std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  }
  // By kind and size, not by dtype identity: a byte-swapped or re-created dtype is the same element type.
  const auto dt = a.dtype();
  const char kind = dt.kind();
  const py::ssize_t size = dt.itemsize();
  int depth = -1;
  if (kind == 'u' && size == 1 && (spec.depths & kImageU8)) depth = CV_8U;
  if (kind == 'u' && size == 2 && (spec.depths & kImageU16)) depth = CV_16U;
  if (kind == 'f' && size == 4 && (spec.depths & kImageF32)) depth = CV_32F;
  if (depth < 0) {
    throw py::type_error(std::string(name) + ": expected dtype " + DepthNames(spec.depths) + ", got " +
                         std::string(py::str(dt)));
  }
  const py::ssize_t channels = a.ndim() == 3 ? a.shape(2) : 1;
  const bool shape_ok = (a.ndim() == 2 && (spec.channels & kOneChannel)) ||
                        (a.ndim() == 3 && channels >= 1 && channels <= 4 && (spec.channels & (1u << channels)));
  if (!shape_ok) {
    throw py::value_error(std::string(name) + ": expected shape " + ShapeNames(spec.channels) + ", got " + ShapeOf(a));
  }
  if (a.shape(0) < 1 || a.shape(1) < 1) throw py::value_error(std::string(name) + ": image is empty " + ShapeOf(a));
  if (!py::cast<bool>(dt.attr("isnative"))) a = a.attr("astype")(dt.attr("newbyteorder")("="));  // documented copy
  const py::ssize_t item = a.itemsize();
  const bool rows_contiguous = a.strides(1) == item * channels && (a.ndim() == 2 || a.strides(2) == item) &&
                               a.strides(0) >= a.shape(1) * item * channels && a.strides(0) % item == 0;
  if (!rows_contiguous) a = py::array::ensure(a, py::array::c_style);  // documented copy
  *keep_alive = a;
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)),
                 CV_MAKETYPE(depth, static_cast<int>(channels)), const_cast<void*>(a.data()),
                 static_cast<size_t>(a.strides(0)));
}

py::array ToArray(const cv::Mat& mat) {
  py::dtype dt;
  switch (mat.depth()) {
    case CV_8U: dt = py::dtype::of<uint8_t>(); break;
    case CV_16U: dt = py::dtype::of<uint16_t>(); break;
    case CV_16S: dt = py::dtype::of<int16_t>(); break;
    case CV_32S: dt = py::dtype::of<int32_t>(); break;
    case CV_32F: dt = py::dtype::of<float>(); break;
    case CV_64F: dt = py::dtype::of<double>(); break;
    default: throw std::runtime_error("ToArray: unsupported cv::Mat depth");
  }
  auto* owner = new cv::Mat(mat);  // shares the buffer; freed with the array
  py::capsule base(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const py::ssize_t item = static_cast<py::ssize_t>(mat.elemSize1());
  std::vector<py::ssize_t> shape{mat.rows, mat.cols},
      strides{static_cast<py::ssize_t>(mat.step[0]), static_cast<py::ssize_t>(mat.elemSize())};
  if (mat.channels() > 1) {
    shape.push_back(mat.channels());
    strides.push_back(item);
  }
  return py::array(dt, shape, strides, owner->data, base);
}

DoubleArray NewPoints(std::size_t n, int k, bool single) {
  if (single) return DoubleArray(std::vector<py::ssize_t>{k});
  return DoubleArray(std::vector<py::ssize_t>{static_cast<py::ssize_t>(n), k});
}

py::array_t<double> ToNumpy(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return a;
}

py::array_t<double> ToNumpyVector(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

}  // namespace stereorig::py_bindings
