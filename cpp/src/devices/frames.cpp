#include "devices/frames.h"

#include <cstring>

#include "stereorig/core/error.h"

namespace stereorig::devices {

Frame AllocateFrame(StreamType stream, PixelFormat format, int width, int height, std::uint8_t** pixels) {
  const int bpp = BytesPerPixel(format);
  Require(bpp > 0, "format", "an uncompressed pixel format");
  Require(width > 0 && height > 0, "size", "positive width and height");
  Frame f;
  f.stream = stream;
  f.format = format;
  f.width = width;
  f.height = height;
  f.stride = static_cast<std::size_t>(width) * static_cast<std::size_t>(bpp);
  const std::size_t bytes = f.stride * static_cast<std::size_t>(height);
  std::shared_ptr<std::uint8_t[]> buffer(new std::uint8_t[bytes]);  // not zeroed: every caller fills it
  *pixels = buffer.get();
  f.data = std::shared_ptr<const std::uint8_t>(buffer, buffer.get());
  return f;
}

}  // namespace stereorig::devices
