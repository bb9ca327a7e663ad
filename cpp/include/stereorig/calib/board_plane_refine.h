#pragma once
// Corner re-localization in the board plane (Datta, Kim and Kanade, "Accurate camera calibration using
// iterative refinement of control points", 2009). With a first calibration, each view is resampled into a
// fronto-parallel, undistorted image of the board, where checker edges are straight and squares square;
// corners refined there carry none of the bias that lens curvature and perspective give an image-space
// refiner, and are mapped back through the camera. Calibrating again on them closes one iteration.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

#include "stereorig/calib/detect.h"
#include "stereorig/calib/target.h"
#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rigid3.h"

namespace stereorig {

// Refines `points` (pixels of the corners `ids` of `target` in `image`) in place, using `camera` and the
// view's `cam_from_board`. A corner whose board-plane refinement fails or moves by more than a quarter
// square keeps its input position. Returns how many corners were updated.
int RefineInBoardPlane(const cv::Mat& image, const CameraModel& camera, const Rigid3d& cam_from_board,
                       const Target& target, const std::vector<int>& ids, std::vector<Eigen::Vector2d>& points,
                       const DetectOptions& options = {});

}  // namespace stereorig
