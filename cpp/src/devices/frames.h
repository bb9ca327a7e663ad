#pragma once
// Frames whose pixels stereorig owns (converted colour, synthesized or decoded images).
#include <cstdint>

#include "stereorig/devices/device.h"

namespace stereorig::devices {

// A frame with a fresh (uninitialized: the caller writes every pixel), tightly packed buffer of width x height pixels
// of `format` (BytesPerPixel bytes each; not kJpeg). `*pixels` receives the writable first byte; the buffer lives as
// long as the Frame.
Frame AllocateFrame(StreamType stream, PixelFormat format, int width, int height, std::uint8_t** pixels);

}  // namespace stereorig::devices
