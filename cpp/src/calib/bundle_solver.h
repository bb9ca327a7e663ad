#pragma once
// The Ceres set-up every calibration bundle in calib/ shares: dense Schur with the per-view board poses
// eliminated first (the camera and rig blocks form the small reduced system), tight tolerances so results
// match OpenCV's to 1e-4 px, and no logging.
#include <ceres/ceres.h>

#include <memory>
#include <vector>

namespace stereorig::calib_internal {

inline ceres::Solver::Options BundleSolverOptions(const std::vector<double*>& poses,
                                                  const std::vector<double*>& shared_blocks, int max_iterations,
                                                  int num_threads = 1) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (double* pose : poses) ordering->AddElementToGroup(pose, 0);
  for (double* block : shared_blocks) ordering->AddElementToGroup(block, 1);
  options.linear_solver_ordering = ordering;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  options.num_threads = num_threads;
  return options;
}

}  // namespace stereorig::calib_internal
