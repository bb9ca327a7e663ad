#include "stereorig/camera/camera_model.h"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <type_traits>
#include "autodiff.h"

#include "stereorig/core/error.h"

namespace stereorig {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxParams = 4 + 8;

bool AllFinite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// The equidistant model is radial in the angle theta = atan(r): its inverse is a 1-D problem,
// theta_d(theta) = r_d, solved by Newton on the monotonic branch (theta_d' > 0, theta in [0, pi/2)).
// About 10x cheaper than the 2-D solve and just as exact.
bool UndistortEquidistant(const double* k, double xd, double yd, double* x_out, double* y_out) {
  const double rd = std::hypot(xd, yd);
  if (rd < 1e-8) {
    // Near the axis theta_d / r = 1 + (k1 - 1/3) r^2 + O(r^4); invert the series.
    const double scale = 1.0 / (1.0 + (k[0] - 1.0 / 3.0) * rd * rd);
    *x_out = xd * scale;
    *y_out = yd * scale;
    return true;
  }
  auto theta_d = [k](double t, double* slope) {
    const double t2 = t * t;
    *slope = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
    return t * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
  };
  const double tol = 1e-15 * (1.0 + rd);
  const double kHalfPi = 1.5707963267948966;
  double t = std::min(rd, 1.5), slope = 1.0, f = 0.0;
  bool converged = false;
  for (int iter = 0; iter < 100; ++iter) {
    f = theta_d(t, &slope) - rd;
    if (!std::isfinite(f) || !(slope > 0)) return false;
    if (std::abs(f) <= tol) {
      converged = true;
      break;
    }
    double next = t - f / slope;
    // Stay inside [0, pi/2): halve the way to the boundary instead of leaving it.
    if (next <= 0) next = 0.5 * t;
    if (next >= kHalfPi) next = 0.5 * (t + kHalfPi);
    if (next == t) {
      converged = std::abs(f) <= 1e3 * tol;  // rounding floor
      break;
    }
    t = next;
  }
  if (!converged) return false;
  const double scale = std::tan(t) / rd;
  *x_out = xd * scale;
  *y_out = yd * scale;
  return true;
}

// Newton's method for Distort(x, y) = (xd, yd) on the normalized plane. The 2x2 Jacobian comes from
// forward-mode autodiff of the model's own Distort, so the Brown-Conrady models invert the same way.
template <typename Model>
bool UndistortNewton2D(const double* dist, double xd, double yd, double* x_out, double* y_out) {
  using Dual = Eigen::AutoDiffScalar<Eigen::Vector2d>;
  Dual d[Model::kNumDist];
  for (int i = 0; i < Model::kNumDist; ++i) d[i] = Dual(dist[i]);

  const double tol = 1e-14 * (1.0 + std::hypot(xd, yd));
  double x = xd, y = yd;
  auto residual = [&](double px, double py, Eigen::Matrix2d* J) {
    Dual X(px, 2, 0), Y(py, 2, 1), XD, YD;
    Model::Distort(d, X, Y, &XD, &YD);
    if (J) {
      J->row(0) = XD.derivatives().transpose();
      J->row(1) = YD.derivatives().transpose();
    }
    return Eigen::Vector2d(XD.value() - xd, YD.value() - yd);
  };
  Eigen::Matrix2d J;
  Eigen::Vector2d r = residual(x, y, &J);
  for (int iter = 0; iter < 100; ++iter) {
    if (!r.allFinite()) return false;
    if (r.norm() <= tol) break;
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-300)) return false;
    const Eigen::Vector2d step = J.inverse() * r;
    // Backtracking keeps Newton from jumping across a fold of strong distortion.
    double lambda = 1.0;
    Eigen::Matrix2d J_new;
    Eigen::Vector2d r_new;
    for (int k = 0; k < 30; ++k) {
      r_new = residual(x - lambda * step[0], y - lambda * step[1], &J_new);
      if (r_new.allFinite() && r_new.norm() < r.norm()) break;
      lambda *= 0.5;
    }
    if (!(r_new.allFinite() && r_new.norm() < r.norm())) {
      // No descent possible: either converged to rounding noise or stuck.
      break;
    }
    x -= lambda * step[0];
    y -= lambda * step[1];
    r = r_new;
    J = J_new;
  }
  // Converged, and on the sheet where the distortion is orientation-preserving (not past a fold), and not past
  // a second fold where the radial factor turns negative: there the Jacobian is positive again but the solution
  // lies mirrored through the centre, a ray pointing away from the pixel.
  if (!(r.norm() <= 1e3 * tol) || !(J.determinant() > 0) || x * xd + y * yd < 0) return false;
  *x_out = x;
  *y_out = y;
  return true;
}

// The inverse of Model::Distort on the normalized plane: none for pinhole, 1-D for the radial-in-angle
// fisheye, 2-D Newton for the rest.
template <typename Model>
bool UndistortNormalized(const double* dist, double xd, double yd, double* x_out, double* y_out) {
  if constexpr (Model::kNumDist == 0) {
    *x_out = xd;
    *y_out = yd;
    return true;
  } else if constexpr (std::is_same_v<Model, EquidistantModel>) {
    return UndistortEquidistant(dist, xd, yd, x_out, y_out);
  } else {
    return UndistortNewton2D<Model>(dist, xd, yd, x_out, y_out);
  }
}

}  // namespace

CameraModel::CameraModel() = default;

CameraModel::CameraModel(ModelId model, int width, int height, std::vector<double> params)
    : model_(model), width_(width), height_(height), params_(std::move(params)) {
  // DispatchModel maps an unknown id to pinhole, so it cannot validate the id; do it here.
  const int id = static_cast<int>(model);
  Require(id >= 0 && id <= static_cast<int>(ModelId::kEquidistant), "model", "unknown model id " + std::to_string(id));
  const int nd = NumDistortion(model);
  Require(width >= 0 && height >= 0, "size", "width and height must be >= 0");
  // Larger than any sensor: a typo's 10^9-pixel maps would otherwise be allocated before anything fails.
  Require(width <= kMaxImageSide && height <= kMaxImageSide, "size",
          "width and height at most " + std::to_string(kMaxImageSide) + " pixels, got " + std::to_string(width) +
              " x " + std::to_string(height));
  Require(static_cast<int>(params_.size()) == 4 + nd, "params",
          std::string("model ") + ModelName(model) + " takes " + std::to_string(4 + nd) +
              " parameters (fx fy cx cy + " + std::to_string(nd) + " distortion), got " +
              std::to_string(params_.size()));
  Require(AllFinite(params_), "params", "all parameters must be finite");
  Require(params_[0] > 0 && params_[1] > 0, "K", "focal lengths fx, fy must be positive");
}

CameraModel CameraModel::FromK(ModelId model, const Eigen::Matrix3d& K, const std::vector<double>& dist, int width,
                               int height) {
  Require(K.allFinite(), "K", "must be finite");
  Require(K(1, 0) == 0 && K(2, 0) == 0 && K(2, 1) == 0 && K(2, 2) == 1, "K",
          "expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  Require(K(0, 1) == 0, "K", "skew K[0,1] must be 0 (no supported model has skew)");
  const int nd = NumDistortion(model);
  std::vector<double> d = dist;
  if (model == ModelId::kPlumbBob && (d.empty() || d.size() == 4)) d.resize(5, 0.0);
  Require(static_cast<int>(d.size()) == nd, "dist",
          std::string("model ") + ModelName(model) + " takes " + std::to_string(nd) + " coefficients" +
              (model == ModelId::kPlumbBob ? " (k1 k2 p1 p2 [k3], or none)" : "") + ", got " +
              std::to_string(dist.size()));
  std::vector<double> params{K(0, 0), K(1, 1), K(0, 2), K(1, 2)};
  params.insert(params.end(), d.begin(), d.end());
  return CameraModel(model, width, height, std::move(params));
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d K;
  K << fx(), 0, cx(), 0, fy(), cy(), 0, 0, 1;
  return K;
}

bool IsRotation(const Eigen::Matrix3d& R) {
  // Files keep 6-9 digits: a rotation read back is orthonormal to about 1e-6.
  return R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-4 &&
         R.determinant() > 0.0;
}

void CameraModel::set_rectification(const Eigen::Matrix3d& R) {
  Require(R.allFinite(), "R", "rectification matrix must be finite");
  Require(IsRotation(R), "R", "a rotation matrix (R^T R = I, det R = +1) as the rectification");
  rectification_ = R;
}

Matrix34d CameraModel::projection() const {
  if (projection_) return *projection_;
  Matrix34d P = Matrix34d::Zero();
  P.leftCols<3>() = K();
  return P;
}

void CameraModel::set_projection(const Matrix34d& P) {
  Require(P.allFinite(), "P", "projection matrix must be finite");
  projection_ = P;
}

namespace {
// A point with a NaN or infinite coordinate, or whose pixel overflows, is not imaged: no inf pixels out.
template <typename Model>
bool ImageOf(const double* params, const double* p, double* uv) {
  if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) return false;
  return ImgFromCam<Model>(params, p, uv) && std::isfinite(uv[0]) && std::isfinite(uv[1]);
}
}  // namespace

bool CameraModel::Project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv) const {
  return DispatchModel(model_,
                       [&](auto model) { return ImageOf<decltype(model)>(params_.data(), p_cam.data(), uv->data()); });
}

void CameraModel::ProjectMany(const double* points, std::size_t n, double* pixels) const {
  DispatchModel(model_, [&](auto model) {
    using Model = decltype(model);
    for (std::size_t i = 0; i < n; ++i) {
      if (!ImageOf<Model>(params_.data(), points + 3 * i, pixels + 2 * i)) pixels[2 * i] = pixels[2 * i + 1] = kNaN;
    }
    return 0;
  });
}

bool CameraModel::ProjectJacobians(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                                   Eigen::Matrix<double, 2, 3>* d_point, Eigen::MatrixXd* d_params) const {
  // One dual number carries the derivatives for 3 point coordinates + up to kMaxParams parameters.
  constexpr int kMaxDerivs = 3 + kMaxParams;
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, kMaxDerivs, 1>>;
  if (!p_cam.allFinite()) return false;
  const int np = num_params();
  Dual p[3], params[kMaxParams], out[2];
  for (int i = 0; i < 3; ++i) p[i] = Dual(p_cam[i], kMaxDerivs, i);
  for (int i = 0; i < np; ++i) params[i] = Dual(params_[i], kMaxDerivs, 3 + i);
  const bool ok = DispatchModel(model_, [&](auto model) { return ImgFromCam<decltype(model)>(params, p, out); });
  if (!ok || !std::isfinite(out[0].value()) || !std::isfinite(out[1].value())) return false;
  if (uv) *uv = Eigen::Vector2d(out[0].value(), out[1].value());
  for (int r = 0; r < 2; ++r) {
    if (d_point) d_point->row(r) = out[r].derivatives().template head<3>().transpose();
  }
  if (d_params) {
    d_params->resize(2, np);
    for (int r = 0; r < 2; ++r) d_params->row(r) = out[r].derivatives().segment(3, np).transpose();
  }
  return true;
}

bool CameraModel::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray) const {
  const double xd = (uv[0] - cx()) / fx();
  const double yd = (uv[1] - cy()) / fy();
  double x, y;
  const bool ok = DispatchModel(
      model_, [&](auto model) { return UndistortNormalized<decltype(model)>(params_.data() + 4, xd, yd, &x, &y); });
  if (!ok) return false;
  *ray = Eigen::Vector3d(x, y, 1.0);
  return true;
}

std::size_t CameraModel::UnprojectMany(const double* pixels, std::size_t n, double* rays) const {
  std::size_t failed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d ray;
    if (Unproject(Eigen::Vector2d(pixels[2 * i], pixels[2 * i + 1]), &ray)) {
      Eigen::Map<Eigen::Vector3d>(rays + 3 * i) = ray;
    } else {
      rays[3 * i] = rays[3 * i + 1] = rays[3 * i + 2] = kNaN;
      ++failed;
    }
  }
  return failed;
}

std::size_t CameraModel::UndistortPoints(const double* pixels, std::size_t n, const Eigen::Matrix3d& R,
                                         const Matrix34d* P, double* out) const {
  Require(R.allFinite() && std::abs(R.determinant()) > 1e-12, "R", "must be a finite, invertible 3x3 matrix");
  Require(P == nullptr || (P->allFinite() && std::abs(P->leftCols<3>().determinant()) > 1e-12), "P",
          "left 3x3 block must be finite and invertible");
  std::size_t failed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d ray;
    bool ok = Unproject(Eigen::Vector2d(pixels[2 * i], pixels[2 * i + 1]), &ray);
    if (ok) {
      Eigen::Vector3d q = R * ray;
      // Like OpenCV, only P's left 3x3 applies: the 4th column (ROS's Tx) moves 3D points, not rays.
      if (P) q = P->leftCols<3>() * q;
      ok = q[2] != 0 && q.allFinite();
      if (ok) {
        out[2 * i] = q[0] / q[2];
        out[2 * i + 1] = q[1] / q[2];
      }
    }
    if (!ok) {
      out[2 * i] = out[2 * i + 1] = kNaN;
      ++failed;
    }
  }
  return failed;
}

bool CameraModel::operator==(const CameraModel& o) const {
  return model_ == o.model_ && width_ == o.width_ && height_ == o.height_ && params_ == o.params_ &&
         rectification_ == o.rectification_ && projection_ == o.projection_ && name == o.name;
}

}  // namespace stereorig
