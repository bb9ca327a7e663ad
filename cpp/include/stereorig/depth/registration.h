#pragma once
// Software registration of a depth camera with a colour camera, from both CameraModels and the pose
// `color_from_depth` (p_color = R p_depth + t).
//
// Depth to colour: every depth sample is unprojected (ray table built once), moved into the colour frame,
// projected through the colour model (distortion included) and splatted over the footprint of its depth pixel
// (the pixel square's image, from the Jacobian of the depth-pixel -> colour-pixel map), keeping the nearest Z per
// colour pixel (a z-buffer: the foreground wins at occlusions). Samples are never interpolated with their
// neighbours, so nothing is smeared across depth edges; colour pixels that no sample reaches (disocclusions,
// outside the depth camera's view) stay holes (NaN).
//
// Colour to depth: each depth sample takes the colour at its projection (bilinear at 1/16 pixel, in integers,
// over the colour pixels that see the same surface, i.e. whose z-buffer depth is within
// `occlusion_tolerance * Z`), and no colour when none does (occluded in the colour camera, or outside its
// image). Every CPU gives the same bytes.
//
// An object holds its tables and scratch buffers; calls on one object are serialized by a mutex (use one object
// per thread for parallel streams).
#include <cstddef>
#include <cstdint>
#include <memory>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rigid3.h"
#include "stereorig/depth/depth_image.h"

namespace stereorig {

// A borrowed 8-bit image with 1, 3 or 4 interleaved channels.
struct ColorView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int channels = 3;
  std::size_t stride = 0;  // bytes between rows
};

struct RegistrationOptions {
  // Colour to depth: a colour pixel shows the depth sample's surface when its z-buffer depth is at least
  // Z * (1 - occlusion_tolerance).
  double occlusion_tolerance = 0.02;
  // Extra half-width of each splat in colour pixels: closes cracks on slanted surfaces (where neighbouring
  // samples' parallax differs), at the price of growing silhouettes by this much.
  double splat_margin = 0.05;
  // Colour to depth in one pass over the rows (each row sampled once the z-buffer rows it reads are final; far
  // less memory traffic), falling back to two full passes for a frame whose geometry needs them. Both give the
  // same bytes; false: always two passes.
  bool row_pipeline = true;
};

class DepthColorRegistration {
 public:
  DepthColorRegistration(const CameraModel& depth_camera, const CameraModel& color_camera,
                         const Rigid3d& color_from_depth, const RegistrationOptions& options = {});
  ~DepthColorRegistration();
  DepthColorRegistration(const DepthColorRegistration&) = delete;
  DepthColorRegistration& operator=(const DepthColorRegistration&) = delete;

  const CameraModel& depth_camera() const;
  const CameraModel& color_camera() const;
  const Rigid3d& color_from_depth() const;
  const RegistrationOptions& options() const;

  // Depth in the colour camera (Z along the colour camera's axis, metres), NaN where no sample lands.
  // depth: the depth camera's size; out: color_width * color_height floats, rows `out_stride` floats apart
  // (0 = color_width).
  void DepthToColor(const DepthView& depth, float* out, std::size_t out_stride = 0) const;

  // Colour for each depth pixel: out is depth_width * depth_height * color.channels bytes (0 where no colour),
  // valid (may be null) depth_width * depth_height bytes, 1 where a colour was assigned. Returns that count.
  std::size_t ColorToDepth(const DepthView& depth, const ColorView& color, std::uint8_t* out,
                           std::uint8_t* valid) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stereorig
