#include "stereorig/depth/depth_image.h"

#include <string>

#include "stereorig/core/error.h"

namespace stereorig {

void RequireValidDepth(const DepthView& depth, const char* argument) {
  Require(depth.data != nullptr && depth.width > 0 && depth.height > 0, argument, "a non-empty depth image");
  const std::size_t item = depth.encoding == DepthEncoding::kUint16 ? 2 : 4;
  Require(depth.stride >= item * static_cast<std::size_t>(depth.width) && depth.stride % item == 0, argument,
          "rows of at least width * " + std::to_string(item) + " bytes, aligned to the element size");
  Require(depth.encoding == DepthEncoding::kFloat32 ||
              (std::isfinite(depth.metres_per_unit) && depth.metres_per_unit > 0.0),
          "depth_scale", "a positive, finite number of metres per unit");
}

}  // namespace stereorig
