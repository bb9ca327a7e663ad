// CalibrateCamera: checks, Zhang's start, Ceres Levenberg-Marquardt, outlier rounds, covariance.
#include "stereorig/calib/calibrate.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

#include "bundle_solver.h"
#include "normal_equations.h"
#include "parameter_mask.h"
#include "reprojection_cost.h"
#include "stereorig/calib/zhang.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"
#include "stereorig/core/parallel.h"
#include "stereorig/core/statistics.h"

namespace stereorig {
namespace {

using calib_internal::CornerReprojection;
using calib_internal::kPoseSize;
using calib_internal::ParameterMask;
using Points3 = std::vector<std::vector<Eigen::Vector3d>>;
using Points2 = std::vector<std::vector<Eigen::Vector2d>>;

void CheckInputs(const Points3& object_points, const Points2& image_points, int width, int height,
                 const CalibrateOptions& options) {
  Require(width > 0 && height > 0, "image_size", "positive (width, height)");
  Require(object_points.size() == image_points.size(), "image_points",
          "one list per view of object_points (" + std::to_string(object_points.size()) + "), got " +
              std::to_string(image_points.size()));
  for (std::size_t v = 0; v < object_points.size(); ++v) {
    const std::string view = "view " + std::to_string(v);
    Require(object_points[v].size() == image_points[v].size(), "image_points",
            "as many points as object_points in " + view + " (" + std::to_string(object_points[v].size()) + "), got " +
                std::to_string(image_points[v].size()));
    if (object_points[v].size() < 4)
      throw CalibrationError(view + " has " + std::to_string(object_points[v].size()) +
                             " points: a board view needs at least 4 (drop it or detect more corners)");
    double extent = 0;
    for (const auto& X : object_points[v]) {
      Require(X.allFinite(), "object_points", "finite values (" + view + ")");
      extent = std::max(extent, X.head<2>().cwiseAbs().maxCoeff());
    }
    for (const auto& X : object_points[v])
      if (std::abs(X.z()) > 1e-9 * std::max(extent, 1.0))
        throw CalibrationError("object_points: " + view +
                               " is not a planar target with z = 0; only planar boards are supported");
    for (std::size_t i = 0; i < image_points[v].size(); ++i) {
      const Eigen::Vector2d& uv = image_points[v][i];
      Require(uv.allFinite(), "image_points", "finite values (" + view + ")");
      // Pixel centres are at integers, so the image covers [-0.5, w - 0.5] x [-0.5, h - 0.5].
      if (uv.x() < -0.5 || uv.y() < -0.5 || uv.x() > width - 0.5 || uv.y() > height - 0.5) {
        char where[160];
        std::snprintf(where, sizeof where, "points inside image_size %dx%d; %s point %zu is at (%.2f, %.2f)", width,
                      height, view.c_str(), i, uv.x(), uv.y());
        Require(false, "image_points", where);
      }
    }
  }
  if (object_points.size() < 3)
    throw CalibrationError("calibration needs at least 3 board views, got " + std::to_string(object_points.size()) +
                           ": take more pictures of the board at different tilts and positions");
  if (options.initial) {
    Require(options.initial->model() == options.model, "initial",
            std::string("a ") + ModelName(options.model) + " camera (the model being calibrated), got " +
                options.initial->model_name());
    Require(options.initial->width() == width && options.initial->height() == height, "initial",
            "a camera of the calibrated image size");
  }
  Require(options.loss_scale > 0, "loss_scale", "a positive scale in pixels");
  Require(options.reject_outliers >= 0, "reject_outliers", "0 (off) or a positive number of sigmas");
  Require(options.max_iterations > 0, "max_iterations", "a positive count");
  // Parameter names and counts are checked before any work (the start values do not matter here).
  calib_internal::MakeParameterMask(options, std::vector<double>(ParameterNames(options.model).size(), 1.0));
}

// Zhang's start: homographies, K, poses, first radial guess; honours the fixed-parameter options.
struct Start {
  std::vector<double> params;
  std::vector<Rigid3d> cam_from_board;
  bool principal_point_assumed = false;
};

Start MakeStart(const Points3& object_points, const Points2& image_points, int width, int height,
                const CalibrateOptions& options) {
  std::vector<Eigen::Matrix3d> hs;
  for (std::size_t v = 0; v < object_points.size(); ++v) {
    std::vector<Eigen::Vector2d> plane;
    for (const auto& X : object_points[v]) plane.push_back(X.head<2>());
    try {
      hs.push_back(FitHomography(plane, image_points[v]));
    } catch (const CalibrationError& e) {
      throw CalibrationError("view " + std::to_string(v) + ": " + e.what());
    }
  }
  Start start;
  Eigen::Matrix3d K;
  if (options.initial) {
    K = options.initial->K();
  } else {
    const IntrinsicsStart intrinsics = IntrinsicsFromHomographies(hs, width, height);
    K = intrinsics.K;
    start.principal_point_assumed = intrinsics.principal_point_assumed;
    if (options.fix_principal_point) {
      K(0, 2) = 0.5 * (width - 1);
      K(1, 2) = 0.5 * (height - 1);
    }
    if (options.fix_aspect_ratio) K(0, 0) = K(1, 1) = 0.5 * (K(0, 0) + K(1, 1));
  }
  for (const auto& H : hs) start.cam_from_board.push_back(PoseFromHomography(K, H));
  std::vector<double> dist;
  if (options.initial) {
    dist = options.initial->dist();
  } else {
    const int num_radial = options.num_radial < 0 ? 2 : options.num_radial;
    dist = InitialDistortion(options.model, K, start.cam_from_board, object_points, image_points, num_radial);
  }
  start.params = {K(0, 0), K(1, 1), K(0, 2), K(1, 2)};
  start.params.insert(start.params.end(), dist.begin(), dist.end());
  return start;
}

std::unique_ptr<ceres::LossFunction> MakeLoss(const CalibrateOptions& options) {
  switch (options.loss) {
    case RobustLoss::kNone: return nullptr;
    case RobustLoss::kHuber: return std::make_unique<ceres::HuberLoss>(options.loss_scale);
    case RobustLoss::kCauchy: return std::make_unique<ceres::CauchyLoss>(options.loss_scale);
  }
  return nullptr;
}

template <typename Model>
class Solver {
 public:
  static constexpr int kNumParams = CornerReprojection<Model>::kNumParams;
  using Cost = ceres::AutoDiffCostFunction<CornerReprojection<Model>, 2, kNumParams, kPoseSize>;

  Solver(const Points3& object_points, const Points2& image_points, int width, int height,
         const CalibrateOptions& options)
      : X_(object_points), uv_(image_points), width_(width), height_(height), options_(options) {}

  CameraCalibrationResult Run() {
    Start start = MakeStart(X_, uv_, width_, height_, options_);
    const ParameterMask mask = calib_internal::MakeParameterMask(options_, start.params);
    for (std::size_t i = 0; i < start.params.size(); ++i)
      if (mask.zeroed[i]) start.params[i] = 0;
    std::copy(start.params.begin(), start.params.end(), params_);
    poses_.resize(X_.size());
    for (std::size_t v = 0; v < X_.size(); ++v) {
      const Eigen::Vector3d w = MatrixToRodrigues(start.cam_from_board[v].R);
      const Eigen::Vector3d& t = start.cam_from_board[v].t;
      poses_[v] = {w.x(), w.y(), w.z(), t.x(), t.y(), t.z()};
    }
    inliers_.resize(X_.size());
    for (std::size_t v = 0; v < X_.size(); ++v) inliers_[v].assign(X_[v].size(), true);

    CameraCalibrationResult result;
    result.principal_point_assumed = start.principal_point_assumed;
    // Outlier rounds: solve, drop corners beyond k sigma, warm-start the next solve; stop when none is new.
    for (int round = 0;; ++round) {
      result.iterations += Solve(mask);
      if (options_.reject_outliers <= 0 || round >= 10) break;
      if (!RejectOutliers(mask.aspect_ratio, &result)) break;
    }
    Fill(mask, &result);
    return result;
  }

 private:
  int Solve(const ParameterMask& mask) {
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options_);
    std::size_t used = 0;
    for (std::size_t v = 0; v < X_.size(); ++v) {
      for (std::size_t i = 0; i < X_[v].size(); ++i) {
        if (!inliers_[v][i]) continue;
        auto* cost = new Cost(new CornerReprojection<Model>(X_[v][i], uv_[v][i], mask.aspect_ratio));
        problem.AddResidualBlock(cost, loss.get(), params_, poses_[v].data());
        ++used;
      }
    }
    if (used * 2 <= static_cast<std::size_t>(mask.NumFree()) + kPoseSize * X_.size())
      throw CalibrationError("too few corners (" + std::to_string(used) + ") for the " +
                             std::to_string(mask.NumFree() + kPoseSize * static_cast<int>(X_.size())) +
                             " unknowns: add views or fix parameters");
    const std::vector<int> fixed = mask.FixedIndices();
    if (static_cast<int>(fixed.size()) == kNumParams) {
      problem.SetParameterBlockConstant(params_);
    } else if (!fixed.empty()) {
      problem.SetManifold(params_, new ceres::SubsetManifold(kNumParams, fixed));
    }
    std::vector<double*> pose_blocks;
    for (auto& pose : poses_) pose_blocks.push_back(pose.data());
    // Threads only pay off on large problems; small ones are dominated by thread start-up.
    const ceres::Solver::Options solver_options = calib_internal::BundleSolverOptions(
        pose_blocks, {params_}, options_.max_iterations, used > 20000 ? ThreadCount(options_.threads) : 1);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    if (summary.termination_type == ceres::FAILURE || !std::isfinite(summary.final_cost))
      throw CalibrationError("the optimization failed (" + summary.message +
                             "): check that the target size matches the images");
    return static_cast<int>(summary.iterations.size());
  }

  Eigen::Vector2d Residual(std::size_t v, std::size_t i, double aspect) const {
    CornerReprojection<Model> f(X_[v][i], uv_[v][i], aspect);
    Eigen::Vector2d r(NAN, NAN);
    f(params_, poses_[v].data(), r.data());
    return r;
  }

  // Re-decides every corner (earlier rejections can come back once the outliers no longer pull the
  // solution): inlier when its residual norm is within k sigma, sigma per coordinate from the median
  // residual norm of the current inliers (a Rayleigh median is 1.1774 sigma), robust to the outliers
  // themselves. True when the inlier set changed.
  // aspect > 0: fx follows aspect * fy (the fx entry is stale while solving).
  bool RejectOutliers(double aspect, CameraCalibrationResult* result) {
    std::vector<double> norms;
    for (std::size_t v = 0; v < X_.size(); ++v)
      for (std::size_t i = 0; i < X_[v].size(); ++i)
        if (inliers_[v][i]) norms.push_back(Residual(v, i, aspect).norm());
    const double limit = options_.reject_outliers * Median(norms) / 1.1774;
    bool changed = false;
    result->rejected.clear();
    for (std::size_t v = 0; v < X_.size(); ++v) {
      for (std::size_t i = 0; i < X_[v].size(); ++i) {
        const double r = Residual(v, i, aspect).norm();
        const bool inlier = r <= limit;
        changed |= inlier != inliers_[v][i];
        inliers_[v][i] = inlier;
        if (!inlier) result->rejected.push_back({static_cast<int>(v), static_cast<int>(i), r});
      }
    }
    for (std::size_t v = 0; v < X_.size(); ++v)
      if (std::count(inliers_[v].begin(), inliers_[v].end(), true) < 4)
        throw CalibrationError("outlier rejection left view " + std::to_string(v) +
                               " with fewer than 4 corners: its detection is probably wrong; remove the image");
    return changed;
  }

  void Fill(const ParameterMask& mask, CameraCalibrationResult* result) {
    if (mask.aspect_ratio > 0) params_[0] = mask.aspect_ratio * params_[1];
    result->camera = CameraModel(Model::kId, width_, height_, std::vector<double>(params_, params_ + kNumParams));
    result->param_names = ParameterNames(Model::kId);
    result->free = mask.free;
    if (mask.aspect_ratio > 0) result->free[0] = false;

    // Free parameters in order; fx's column is zero when it follows fy, so it is never among them.
    std::vector<int> F;
    for (int i = 0; i < kNumParams; ++i)
      if (mask.free[static_cast<std::size_t>(i)]) F.push_back(i);
    const int nf = static_cast<int>(F.size());
    const int V = static_cast<int>(X_.size());
    calib_internal::NormalEquations ne(nf, V);

    double sum_sq = 0;
    std::size_t kept = 0;
    result->per_view_rms.assign(X_.size(), 0);
    result->residuals.resize(X_.size());
    result->cam_from_board.resize(X_.size());
    for (std::size_t v = 0; v < X_.size(); ++v) {
      double view_sq = 0;
      std::size_t view_n = 0;
      result->residuals[v].resize(X_[v].size());
      for (std::size_t i = 0; i < X_[v].size(); ++i) {
        Cost cost(new CornerReprojection<Model>(X_[v][i], uv_[v][i], mask.aspect_ratio));
        Eigen::Vector2d r;
        Eigen::Matrix<double, 2, kNumParams, Eigen::RowMajor> Jc;
        Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor> Jp;
        const double* blocks[2] = {params_, poses_[v].data()};
        double* jacobians[2] = {Jc.data(), Jp.data()};
        if (!cost.Evaluate(blocks, r.data(), jacobians)) r.setConstant(NAN);
        result->residuals[v][i] = r;
        if (!inliers_[v][i]) continue;
        view_sq += r.squaredNorm();
        ++view_n;
        Eigen::Matrix<double, 2, Eigen::Dynamic> Jf(2, nf);
        for (int k = 0; k < nf; ++k) Jf.col(k) = Jc.col(F[static_cast<std::size_t>(k)]);
        ne.Add(static_cast<int>(v), Jf, Jp);
      }
      result->per_view_rms[v] = view_n ? std::sqrt(view_sq / static_cast<double>(view_n)) : NAN;
      sum_sq += view_sq;
      kept += view_n;
      const Eigen::Vector3d w(poses_[v][0], poses_[v][1], poses_[v][2]);
      result->cam_from_board[v] =
          Rigid3d(RodriguesToMatrix(w), Eigen::Vector3d(poses_[v][3], poses_[v][4], poses_[v][5]));
    }
    result->inliers = inliers_;
    result->rms = std::sqrt(sum_sq / static_cast<double>(kept));
    if (!std::isfinite(result->rms))
      throw CalibrationError("the solution puts board corners behind the camera: check the target size");

    const double dof = 2.0 * static_cast<double>(kept) - nf - kPoseSize * V;
    result->sigma = std::sqrt(sum_sq / dof);
    calib_internal::Covariances cov;
    if (!calib_internal::InvertNormalEquations(ne, result->sigma * result->sigma, &cov))
      throw CalibrationError(
          "the camera parameters are not observable from these views (the normal equations are singular): tilt the "
          "board by 20-45 degrees in several views, cover the image, or fix parameters");
    result->covariance = Eigen::MatrixXd::Zero(kNumParams, kNumParams);
    for (int a = 0; a < nf; ++a)
      for (int b = 0; b < nf; ++b)
        result->covariance(F[static_cast<std::size_t>(a)], F[static_cast<std::size_t>(b)]) = cov.camera(a, b);
    if (mask.aspect_ratio > 0) {
      // fx = ratio * fy: its covariance row is the ratio times fy's.
      result->covariance.row(0) = mask.aspect_ratio * result->covariance.row(1);
      result->covariance.col(0) = mask.aspect_ratio * result->covariance.col(1);
    }
    result->std = result->covariance.diagonal().cwiseMax(0).cwiseSqrt();
    result->pose_std.resize(V, 6);
    for (int v = 0; v < V; ++v)
      result->pose_std.row(v) = cov.poses[static_cast<std::size_t>(v)].diagonal().cwiseMax(0).cwiseSqrt().transpose();
    if (result->free[1] && result->std(1) > 0.1 * std::abs(params_[1]))
      throw CalibrationError("the focal length is not observable from these views (fy = " + std::to_string(params_[1]) +
                             " +- " + std::to_string(result->std(1)) +
                             " px): tilt the board by 20-45 degrees in several views");
  }

  const Points3& X_;
  const Points2& uv_;
  int width_, height_;
  const CalibrateOptions& options_;
  double params_[kNumParams] = {};
  std::vector<std::array<double, kPoseSize>> poses_;
  std::vector<std::vector<bool>> inliers_;
};

}  // namespace

CameraCalibrationResult CalibrateCamera(const Points3& object_points, const Points2& image_points, int width,
                                        int height, const CalibrateOptions& options) {
  CheckInputs(object_points, image_points, width, height, options);
  return DispatchModel(options.model, [&](auto model) {
    return Solver<decltype(model)>(object_points, image_points, width, height, options).Run();
  });
}

std::vector<double> ProjectionUncertainty(const CameraCalibrationResult& result, const double* pixels, std::size_t n) {
  const CameraModel& camera = result.camera;
  Require(result.covariance.rows() == camera.num_params(), "result", "a calibration result with a covariance");
  std::vector<double> out(n, NAN);
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector3d ray;
    if (!camera.Unproject(Eigen::Vector2d(pixels[2 * k], pixels[2 * k + 1]), &ray)) continue;
    Eigen::MatrixXd J;
    if (!camera.ProjectJacobians(ray, nullptr, nullptr, &J)) continue;
    const Eigen::Matrix2d S = J * result.covariance * J.transpose();
    // Larger eigenvalue of the symmetric 2x2: the worst direction's variance.
    const double mean = 0.5 * (S(0, 0) + S(1, 1));
    const double diff = 0.5 * (S(0, 0) - S(1, 1));
    out[k] = std::sqrt(std::max(0.0, mean + std::sqrt(diff * diff + S(0, 1) * S(0, 1))));
  }
  return out;
}

}  // namespace stereorig
