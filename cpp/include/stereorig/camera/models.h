#pragma once
// Camera models as small stateless types, templated on the scalar so that the same code runs on
// double, on Eigen::AutoDiffScalar (Jacobians here) and on ceres::Jet (calibration).
//
// Every model maps a point in the camera frame to pixels in three steps:
//   normalize   (x, y) = (X / Z, Y / Z)             -- points with Z <= 0 are not imaged
//   distort     (xd, yd) = Distort(dist, x, y)      -- the model-specific part, on the normalized plane
//   intrinsics  (u, v) = (fx xd + cx, fy yd + cy)
// Parameters are stored as one flat array: fx fy cx cy, then the distortion coefficients in
// OpenCV/ROS order. Pixel centres sit at integer coordinates (OpenCV's convention).
#include <cmath>
#include <string>

namespace stereorig {

enum class ModelId : int { kPinhole = 0, kPlumbBob = 1, kRationalPolynomial = 2, kEquidistant = 3 };

// Brown-Conrady's composition shared by plumb_bob and rational_polynomial: a radial factor plus
// the tangential (decentering) terms p1, p2.
template <typename T>
void RadialTangential(const T& radial, const T& p1, const T& p2, const T& x, const T& y, const T& r2, T* xd, T* yd) {
  const T xy2 = T(2) * x * y;
  *xd = x * radial + p1 * xy2 + p2 * (r2 + T(2) * x * x);
  *yd = y * radial + p1 * (r2 + T(2) * y * y) + p2 * xy2;
}

// No distortion: K [R|t].
struct PinholeModel {
  static constexpr ModelId kId = ModelId::kPinhole;
  static constexpr const char* kName = "pinhole";
  static constexpr int kNumDist = 0;
  template <typename T>
  static void Distort(const T* /*dist*/, const T& x, const T& y, T* xd, T* yd) {
    *xd = x;
    *yd = y;
  }
};

// Brown-Conrady, OpenCV's default and ROS's "plumb_bob": k1 k2 p1 p2 k3.
struct PlumbBobModel {
  static constexpr ModelId kId = ModelId::kPlumbBob;
  static constexpr const char* kName = "plumb_bob";
  static constexpr int kNumDist = 5;
  template <typename T>
  static void Distort(const T* d, const T& x, const T& y, T* xd, T* yd) {
    const T r2 = x * x + y * y;
    RadialTangential<T>(T(1) + r2 * (d[0] + r2 * (d[1] + r2 * d[4])), d[2], d[3], x, y, r2, xd, yd);
  }
};

// OpenCV's CALIB_RATIONAL_MODEL, ROS's "rational_polynomial": k1 k2 p1 p2 k3 k4 k5 k6.
struct RationalPolynomialModel {
  static constexpr ModelId kId = ModelId::kRationalPolynomial;
  static constexpr const char* kName = "rational_polynomial";
  static constexpr int kNumDist = 8;
  template <typename T>
  static void Distort(const T* d, const T& x, const T& y, T* xd, T* yd) {
    const T r2 = x * x + y * y;
    const T num = T(1) + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    const T den = T(1) + r2 * (d[5] + r2 * (d[6] + r2 * d[7]));
    RadialTangential<T>(num / den, d[2], d[3], x, y, r2, xd, yd);
  }
};

// Kannala-Brandt equidistant fisheye as cv::fisheye and ROS's "equidistant": k1 k2 k3 k4 on theta.
struct EquidistantModel {
  static constexpr ModelId kId = ModelId::kEquidistant;
  static constexpr const char* kName = "equidistant";
  static constexpr int kNumDist = 4;
  template <typename T>
  static void Distort(const T* d, const T& x, const T& y, T* xd, T* yd) {
    using std::atan;
    using std::sqrt;
    const T r2 = x * x + y * y;
    T scale;
    if (r2 < T(1e-16)) {
      // theta_d / r near the axis, by series: avoids 0/0 and sqrt's infinite derivative at 0.
      scale = T(1) + (d[0] - T(1.0 / 3.0)) * r2;
    } else {
      const T r = sqrt(r2);
      const T theta = atan(r);
      const T t2 = theta * theta;
      const T theta_d = theta * (T(1) + t2 * (d[0] + t2 * (d[1] + t2 * (d[2] + t2 * d[3]))));
      scale = theta_d / r;
    }
    *xd = x * scale;
    *yd = y * scale;
  }
};

// Pixels of a camera-frame point. Returns false (and leaves uv untouched) for Z <= 0.
template <typename Model, typename T>
bool ImgFromCam(const T* params, const T* p_cam, T* uv) {
  if (!(p_cam[2] > T(0))) return false;
  const T x = p_cam[0] / p_cam[2];
  const T y = p_cam[1] / p_cam[2];
  T xd, yd;
  Model::Distort(params + 4, x, y, &xd, &yd);
  uv[0] = params[0] * xd + params[2];
  uv[1] = params[1] * yd + params[3];
  return true;
}

// Calls f.template operator()<Model>() for the model with the given id; the one place that
// turns a runtime model id into a compile-time type.
template <typename F>
decltype(auto) DispatchModel(ModelId id, F&& f) {
  switch (id) {
    case ModelId::kPinhole: return f(PinholeModel{});
    case ModelId::kPlumbBob: return f(PlumbBobModel{});
    case ModelId::kRationalPolynomial: return f(RationalPolynomialModel{});
    case ModelId::kEquidistant: return f(EquidistantModel{});
  }
  return f(PinholeModel{});  // unreachable: ids are validated when a CameraModel is built
}

// Number of distortion coefficients of a model.
int NumDistortion(ModelId id);
// "pinhole", "plumb_bob", "rational_polynomial", "equidistant".
const char* ModelName(ModelId id);
// Parses a model name; "fisheye" is accepted for "equidistant". Throws InvalidArgument naming `argument`.
ModelId ParseModelName(const std::string& name, const char* argument = "model");

}  // namespace stereorig
