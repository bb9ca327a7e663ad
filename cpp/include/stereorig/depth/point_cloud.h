#pragma once
// Depth images to point clouds with a CameraModel. Distortion is handled exactly: each pixel centre is
// unprojected through the model once (DepthRayTable, built per camera), then every frame is a multiply per pixel.
//   point(u, v) = Z(u, v) * (x, y, 1),  (x, y, 1) the ray of pixel (u, v) with z = 1.
// Organized clouds are H x W x 3 float32 in the camera frame, metres, NaN where there is no value.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "stereorig/camera/camera_model.h"
#include "stereorig/depth/depth_image.h"

namespace stereorig {

// Rays (x, y) with z = 1 of every pixel centre of a camera, as two float planes (row-major). Pixels where the
// model does not invert (Unproject fails) hold NaN, so their points are NaN too.
class DepthRayTable {
 public:
  explicit DepthRayTable(const CameraModel& camera);
  const CameraModel& camera() const { return camera_; }
  int width() const { return camera_.width(); }
  int height() const { return camera_.height(); }
  const float* x() const { return x_.data(); }
  const float* y() const { return y_.data(); }
  std::size_t num_invalid() const { return num_invalid_; }

 private:
  CameraModel camera_;
  std::vector<float> x_, y_;
  std::size_t num_invalid_ = 0;
};

// Depths outside [min_depth, max_depth] (metres) count as no value.
struct DepthRange {
  double min_depth = 0.0;
  double max_depth = INFINITY;
};

// Organized cloud: out has width * height * 3 floats. depth must have the table's size (InvalidArgument
// naming "depth" otherwise). Returns the number of valid points.
std::size_t DepthToOrganizedPoints(const DepthRayTable& rays, const DepthView& depth, float* out,
                                   const DepthRange& range = {});

// Normals of an organized cloud (width * height * 3 floats in, same out): the cross product of the horizontal
// and vertical tangents from the 4-neighbours (central differences, one-sided where a neighbour is missing or
// across a depth jump larger than max_relative_jump * Z), unit length, oriented towards the camera (n . p < 0).
// NaN where a tangent cannot be formed. Returns the number of valid normals.
std::size_t OrganizedNormals(const float* points, int width, int height, float* normals,
                             double max_relative_jump = 0.05);

// The valid (finite) points of an organized cloud, with their pixel indices (y * width + x), in row order.
void CompactPoints(const float* points, std::size_t count, std::vector<float>* xyz, std::vector<std::uint32_t>* index);

}  // namespace stereorig
