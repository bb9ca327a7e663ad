// StereoCalibrate: board poses and rig start from each camera, joint Levenberg-Marquardt, covariance.
#include "stereorig/calib/stereo_calibrate.h"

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
#include "stereorig/core/statistics.h"

namespace stereorig {
namespace {

using calib_internal::CornerReprojection;
using calib_internal::kPoseSize;
using Points3 = std::vector<std::vector<Eigen::Vector3d>>;
using Points2 = std::vector<std::vector<Eigen::Vector2d>>;
using Pose = std::array<double, kPoseSize>;

// A right-camera corner: project(right, rig * (left_from_board * X)) - observed.
template <typename Model>
struct RigCornerReprojection {
  static constexpr int kNumParams = 4 + Model::kNumDist;
  RigCornerReprojection(const Eigen::Vector3d& X, const Eigen::Vector2d& uv, double aspect)
      : inner(X, uv, 0), aspect_ratio(aspect) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* rig, const T* pose, T* residual) const {
    const T Xb[3] = {T(inner.X.x()), T(inner.X.y()), T(inner.X.z())};
    T pl[3], pr[3];
    ceres::AngleAxisRotatePoint(pose, Xb, pl);
    for (int k = 0; k < 3; ++k) pl[k] += pose[3 + k];
    ceres::AngleAxisRotatePoint(rig, pl, pr);
    for (int k = 0; k < 3; ++k) pr[k] += rig[3 + k];
    T params[kNumParams];
    for (int i = 0; i < kNumParams; ++i) params[i] = intrinsics[i];
    if (aspect_ratio > 0) params[0] = T(aspect_ratio) * intrinsics[1];
    T projected[2];
    if (!ImgFromCam<Model, T>(params, pr, projected)) return false;
    residual[0] = projected[0] - T(inner.uv.x());
    residual[1] = projected[1] - T(inner.uv.y());
    return true;
  }

  CornerReprojection<Model> inner;  // holds X and uv
  double aspect_ratio;
};

ceres::CostFunction* LeftCost(ModelId model, const Eigen::Vector3d& X, const Eigen::Vector2d& uv, double aspect) {
  return DispatchModel(model, [&](auto m) -> ceres::CostFunction* {
    using M = decltype(m);
    return new ceres::AutoDiffCostFunction<CornerReprojection<M>, 2, 4 + M::kNumDist, kPoseSize>(
        new CornerReprojection<M>(X, uv, aspect));
  });
}

ceres::CostFunction* RightCost(ModelId model, const Eigen::Vector3d& X, const Eigen::Vector2d& uv, double aspect) {
  return DispatchModel(model, [&](auto m) -> ceres::CostFunction* {
    using M = decltype(m);
    return new ceres::AutoDiffCostFunction<RigCornerReprojection<M>, 2, 4 + M::kNumDist, kPoseSize, kPoseSize>(
        new RigCornerReprojection<M>(X, uv, aspect));
  });
}

Pose ToPose(const Rigid3d& T) {
  const Eigen::Vector3d w = MatrixToRodrigues(T.R);
  return {w.x(), w.y(), w.z(), T.t.x(), T.t.y(), T.t.z()};
}

Rigid3d FromPose(const Pose& p) {
  return Rigid3d(RodriguesToMatrix(Eigen::Vector3d(p[0], p[1], p[2])), Eigen::Vector3d(p[3], p[4], p[5]));
}

// cam_from_board of one view from the camera's undistorted rays (homography on the normalized plane).
Rigid3d BoardPose(const CameraModel& camera, const std::vector<Eigen::Vector3d>& X,
                  const std::vector<Eigen::Vector2d>& uv, int pair, const char* side) {
  std::vector<double> px(2 * uv.size()), norm(2 * uv.size());
  for (std::size_t i = 0; i < uv.size(); ++i) px[2 * i] = uv[i].x(), px[2 * i + 1] = uv[i].y();
  camera.UndistortPoints(px.data(), uv.size(), Eigen::Matrix3d::Identity(), nullptr, norm.data());
  std::vector<Eigen::Vector2d> plane, rays;
  for (std::size_t i = 0; i < uv.size(); ++i) {
    if (!std::isfinite(norm[2 * i])) continue;
    plane.push_back(X[i].head<2>());
    rays.emplace_back(norm[2 * i], norm[2 * i + 1]);
  }
  try {
    return PoseFromHomography(Eigen::Matrix3d::Identity(), FitHomography(plane, rays));
  } catch (const CalibrationError& e) {
    throw CalibrationError("pair " + std::to_string(pair) + ", " + side + " image: " + e.what());
  }
}

void CheckInputs(const Points3& X, const Points2& l, const Points2& r, const CameraModel& left,
                 const CameraModel& right) {
  Require(l.size() == X.size() && r.size() == X.size(), "left_points",
          "one list per pair for object_points, left_points and right_points (got " + std::to_string(X.size()) + ", " +
              std::to_string(l.size()) + ", " + std::to_string(r.size()) + ")");
  Require(left.width() == right.width() && left.height() == right.height(), "right_camera",
          "the left camera's image size (" + std::to_string(left.width()) + "x" + std::to_string(left.height()) + ")");
  for (std::size_t i = 0; i < X.size(); ++i) {
    const std::string pair = "pair " + std::to_string(i);
    Require(l[i].size() == X[i].size() && r[i].size() == X[i].size(), "right_points",
            "as many points as object_points in " + pair);
    if (X[i].size() < 4) throw CalibrationError(pair + " has fewer than 4 corners seen by both cameras");
    for (const auto& p : X[i])
      if (!p.allFinite() || std::abs(p.z()) > 1e-9 * std::max(1.0, p.head<2>().norm()))
        throw CalibrationError("object_points: " + pair + " is not a finite planar target with z = 0");
    for (const auto& p : l[i]) Require(p.allFinite(), "left_points", "finite values (" + pair + ")");
    for (const auto& p : r[i]) Require(p.allFinite(), "right_points", "finite values (" + pair + ")");
  }
}

}  // namespace

StereoCalibrationResult StereoCalibrate(const Points3& object_points, const Points2& left_points,
                                        const Points2& right_points, const CameraModel& left_camera,
                                        const CameraModel& right_camera, const StereoCalibrateOptions& options) {
  CheckInputs(object_points, left_points, right_points, left_camera, right_camera);
  const std::size_t min_pairs = options.fix_intrinsics ? 1 : 3;
  if (object_points.size() < min_pairs)
    throw CalibrationError("stereo calibration needs at least " + std::to_string(min_pairs) +
                           " pairs where both cameras see the board, got " + std::to_string(object_points.size()));
  StereoCalibrationResult result;

  // Starts: each pair's board pose in both cameras, so each pair's own right_from_left; the rig starts at
  // their element-wise median (robust to a bad pair), and pairs far from it are dropped.
  std::vector<Rigid3d> left_from_board, pair_rig;
  for (std::size_t i = 0; i < object_points.size(); ++i) {
    const Rigid3d lb = BoardPose(left_camera, object_points[i], left_points[i], static_cast<int>(i), "left");
    const Rigid3d rb = BoardPose(right_camera, object_points[i], right_points[i], static_cast<int>(i), "right");
    left_from_board.push_back(lb);
    pair_rig.push_back(rb * lb.Inverse());
  }
  Pose rig{};
  for (int k = 0; k < kPoseSize; ++k) {
    std::vector<double> values;
    for (const auto& T : pair_rig) values.push_back(ToPose(T)[static_cast<std::size_t>(k)]);
    rig[static_cast<std::size_t>(k)] = Median(values);
  }
  const Eigen::Matrix3d R0 = FromPose(rig).R;
  std::vector<int> used;
  for (std::size_t i = 0; i < pair_rig.size(); ++i) {
    const double angle = MatrixToRodrigues(pair_rig[i].R * R0.transpose()).norm() * 180.0 / M_PI;
    if (angle > options.max_pair_rotation_deg) {
      result.dropped.push_back({static_cast<int>(i), "its own left-to-right rotation differs from the others' by " +
                                                         std::to_string(angle) +
                                                         " degrees (corner order flipped between the images?)"});
    } else {
      used.push_back(static_cast<int>(i));
    }
  }
  if (used.size() < min_pairs)
    throw CalibrationError("only " + std::to_string(used.size()) + " of " + std::to_string(pair_rig.size()) +
                           " pairs agree on the rig pose: check that both images of each pair show the same board "
                           "with the same corner order");

  // Parameter blocks.
  const ModelId ml = left_camera.model(), mr = right_camera.model();
  std::vector<double> pl = left_camera.params(), pr = right_camera.params();
  CalibrateOptions lo = options.left, ro = options.right;
  lo.model = ml, ro.model = mr;
  const calib_internal::ParameterMask mask_l = calib_internal::MakeParameterMask(lo, pl);
  const calib_internal::ParameterMask mask_r = calib_internal::MakeParameterMask(ro, pr);
  for (std::size_t i = 0; i < pl.size(); ++i)
    if (mask_l.zeroed[i] && !options.fix_intrinsics) pl[i] = 0;
  for (std::size_t i = 0; i < pr.size(); ++i)
    if (mask_r.zeroed[i] && !options.fix_intrinsics) pr[i] = 0;
  std::vector<Pose> poses;
  for (int i : used) poses.push_back(ToPose(left_from_board[static_cast<std::size_t>(i)]));

  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.loss == RobustLoss::kHuber) loss = std::make_unique<ceres::HuberLoss>(options.loss_scale);
  if (options.loss == RobustLoss::kCauchy) loss = std::make_unique<ceres::CauchyLoss>(options.loss_scale);
  for (std::size_t k = 0; k < used.size(); ++k) {
    const auto i = static_cast<std::size_t>(used[k]);
    for (std::size_t j = 0; j < object_points[i].size(); ++j) {
      problem.AddResidualBlock(LeftCost(ml, object_points[i][j], left_points[i][j], mask_l.aspect_ratio), loss.get(),
                               pl.data(), poses[k].data());
      problem.AddResidualBlock(RightCost(mr, object_points[i][j], right_points[i][j], mask_r.aspect_ratio), loss.get(),
                               pr.data(), rig.data(), poses[k].data());
    }
  }
  auto hold = [&](std::vector<double>& block, const calib_internal::ParameterMask& mask) {
    const std::vector<int> fixed = mask.FixedIndices();
    if (options.fix_intrinsics || fixed.size() == block.size())
      problem.SetParameterBlockConstant(block.data());
    else if (!fixed.empty())
      problem.SetManifold(block.data(), new ceres::SubsetManifold(static_cast<int>(block.size()), fixed));
  };
  hold(pl, mask_l);
  hold(pr, mask_r);
  std::vector<double*> pose_blocks;
  for (auto& p : poses) pose_blocks.push_back(p.data());
  const ceres::Solver::Options so =
      calib_internal::BundleSolverOptions(pose_blocks, {pl.data(), pr.data(), rig.data()}, options.max_iterations);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (summary.termination_type == ceres::FAILURE || !std::isfinite(summary.final_cost))
    throw CalibrationError("the stereo optimization failed (" + summary.message + ")");
  result.iterations = static_cast<int>(summary.iterations.size());
  if (mask_l.aspect_ratio > 0) pl[0] = mask_l.aspect_ratio * pl[1];
  if (mask_r.aspect_ratio > 0) pr[0] = mask_r.aspect_ratio * pr[1];

  result.left = CameraModel(ml, left_camera.width(), left_camera.height(), pl);
  result.right = CameraModel(mr, right_camera.width(), right_camera.height(), pr);
  result.left.name = left_camera.name;
  result.right.name = right_camera.name;
  result.right_from_left = FromPose(rig);
  result.pairs = used;
  const Eigen::Vector3d& T = result.right_from_left.t;
  Eigen::Matrix3d Tx;
  Tx << 0, -T.z(), T.y(), T.z(), 0, -T.x(), -T.y(), T.x(), 0;
  result.E = Tx * result.right_from_left.R;
  result.F = result.right.K().inverse().transpose() * result.E * result.left.K().inverse();
  if (std::abs(result.F(2, 2)) > 1e-12) result.F /= result.F(2, 2);

  // Free parameters: left's, right's, then the rig's 6.
  std::vector<std::string> names_l = ParameterNames(ml), names_r = ParameterNames(mr);
  const int nl = static_cast<int>(pl.size()), nr = static_cast<int>(pr.size());
  std::vector<int> free;  // indices into the full vector [left | right | rig]
  if (!options.fix_intrinsics) {
    for (int i = 0; i < nl; ++i)
      if (mask_l.free[static_cast<std::size_t>(i)]) free.push_back(i);
    for (int i = 0; i < nr; ++i)
      if (mask_r.free[static_cast<std::size_t>(i)]) free.push_back(nl + i);
  }
  for (int k = 0; k < kPoseSize; ++k) free.push_back(nl + nr + k);
  for (const auto& n : names_l) result.param_names.push_back("left." + n);
  for (const auto& n : names_r) result.param_names.push_back("right." + n);
  for (const char* n : {"rx", "ry", "rz", "tx", "ty", "tz"}) result.param_names.emplace_back(n);
  const int full = nl + nr + kPoseSize;
  std::vector<int> column(static_cast<std::size_t>(full), -1);
  for (std::size_t k = 0; k < free.size(); ++k) column[static_cast<std::size_t>(free[k])] = static_cast<int>(k);
  const int nf = static_cast<int>(free.size());
  calib_internal::NormalEquations ne(nf, static_cast<int>(used.size()));

  double sum_l = 0, sum_r = 0;
  std::size_t n_corners = 0;
  const Eigen::Matrix3d K1 = result.left.K(), K2 = result.right.K();
  for (std::size_t k = 0; k < used.size(); ++k) {
    const auto i = static_cast<std::size_t>(used[k]);
    double pair_sq = 0;
    std::vector<double> l_px, r_px;
    for (std::size_t j = 0; j < object_points[i].size(); ++j) {
      // Left corner.
      std::unique_ptr<ceres::CostFunction> cl(
          LeftCost(ml, object_points[i][j], left_points[i][j], mask_l.aspect_ratio));
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor> Ji(2, nl), Jr(2, nr);
      Eigen::Matrix<double, 2, 6, Eigen::RowMajor> Jp, Jg;
      {
        const double* blocks[2] = {pl.data(), poses[k].data()};
        double* jac[2] = {Ji.data(), Jp.data()};
        cl->Evaluate(blocks, r.data(), jac);
      }
      Eigen::Matrix<double, 2, Eigen::Dynamic> Jc = Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, nf);
      for (int c = 0; c < nl; ++c)
        if (column[static_cast<std::size_t>(c)] >= 0) Jc.col(column[static_cast<std::size_t>(c)]) = Ji.col(c);
      ne.Add(static_cast<int>(k), Jc, Jp);
      sum_l += r.squaredNorm();
      pair_sq += r.squaredNorm();
      // Right corner.
      std::unique_ptr<ceres::CostFunction> cr(
          RightCost(mr, object_points[i][j], right_points[i][j], mask_r.aspect_ratio));
      {
        const double* blocks[3] = {pr.data(), rig.data(), poses[k].data()};
        double* jac[3] = {Jr.data(), Jg.data(), Jp.data()};
        cr->Evaluate(blocks, r.data(), jac);
      }
      Jc.setZero();
      for (int c = 0; c < nr; ++c)
        if (column[static_cast<std::size_t>(nl + c)] >= 0) Jc.col(column[static_cast<std::size_t>(nl + c)]) = Jr.col(c);
      for (int c = 0; c < kPoseSize; ++c) Jc.col(column[static_cast<std::size_t>(nl + nr + c)]) = Jg.col(c);
      ne.Add(static_cast<int>(k), Jc, Jp);
      sum_r += r.squaredNorm();
      pair_sq += r.squaredNorm();
      l_px.insert(l_px.end(), {left_points[i][j].x(), left_points[i][j].y()});
      r_px.insert(r_px.end(), {right_points[i][j].x(), right_points[i][j].y()});
    }
    const std::size_t n = object_points[i].size();
    n_corners += n;
    result.per_pair_rms.push_back(std::sqrt(pair_sq / (2.0 * static_cast<double>(n))));
    // Epipolar error on ideal (undistorted) pixels: distance of each right point to the line F x_left.
    std::vector<double> lu(2 * n), ru(2 * n);
    Matrix34d P1 = Matrix34d::Zero(), P2 = Matrix34d::Zero();
    P1.leftCols<3>() = K1;
    P2.leftCols<3>() = K2;
    result.left.UndistortPoints(l_px.data(), n, Eigen::Matrix3d::Identity(), &P1, lu.data());
    result.right.UndistortPoints(r_px.data(), n, Eigen::Matrix3d::Identity(), &P2, ru.data());
    double epi = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const Eigen::Vector3d line = result.F * Eigen::Vector3d(lu[2 * j], lu[2 * j + 1], 1);
      const double d = line.dot(Eigen::Vector3d(ru[2 * j], ru[2 * j + 1], 1)) / line.head<2>().norm();
      epi += d * d;
    }
    result.per_pair_epipolar_rms.push_back(std::sqrt(epi / static_cast<double>(n)));
    result.left_from_board.push_back(FromPose(poses[k]));
  }
  const double nc = static_cast<double>(n_corners);
  result.rms_left = std::sqrt(sum_l / nc);
  result.rms_right = std::sqrt(sum_r / nc);
  result.rms = std::sqrt((sum_l + sum_r) / (2 * nc));
  const double dof = 4.0 * nc - nf - kPoseSize * static_cast<double>(used.size());
  if (!(dof > 0)) throw CalibrationError("too few corners for the unknowns of the stereo calibration");
  result.sigma = std::sqrt((sum_l + sum_r) / dof);
  calib_internal::Covariances cov;
  if (!calib_internal::InvertNormalEquations(ne, result.sigma * result.sigma, &cov))
    throw CalibrationError("the stereo parameters are not observable from these pairs (singular normal equations)");
  result.covariance = Eigen::MatrixXd::Zero(full, full);
  for (int a = 0; a < nf; ++a)
    for (int b = 0; b < nf; ++b)
      result.covariance(free[static_cast<std::size_t>(a)], free[static_cast<std::size_t>(b)]) = cov.camera(a, b);
  result.std = result.covariance.diagonal().cwiseMax(0).cwiseSqrt();
  result.rotation_std = result.std.segment<3>(nl + nr);
  result.translation_std = result.std.segment<3>(nl + nr + 3);
  const Eigen::Matrix3d St = result.covariance.block<3, 3>(nl + nr + 3, nl + nr + 3);
  const Eigen::Vector3d u = T.normalized();
  result.baseline_std = std::sqrt(std::max(0.0, u.dot(St * u)));
  // Two cameras at one place (the same images given as both sides, or one camera twice) fit perfectly with
  // T = 0, and every later step (rectification, depth) would divide by it.
  std::vector<double> distances;
  for (const Rigid3d& pose : result.left_from_board) distances.push_back(pose.t.norm());
  const double distance = distances.empty() ? 1.0 : Median(distances);
  const double baseline = T.norm();
  if (!(baseline > 3.0 * result.baseline_std) || !(baseline > 1e-4 * distance)) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "the baseline |T| = %.3g m (+- %.2g m) is not significantly above zero (boards at %.2g m): are the "
                  "left and right images from two different cameras?",
                  baseline, result.baseline_std, distance);
    throw CalibrationError(msg);
  }
  return result;
}

}  // namespace stereorig
