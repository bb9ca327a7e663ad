#pragma once
// The Kinect's frame timestamps in seconds.
//
// libfreenect hands each frame's 32-bit timestamp through unchanged: it is the little-endian `timestamp`
// field of the last USB isochronous packet header of the frame (cameras.c: strm->timestamp =
// fn_le32(hdr->timestamp)). libfreenect's source does not state its rate; we use 60 MHz, the OpenKinect
// community's figure (30 fps frames 2,000,000 ticks apart), which test_freenect_real checks against the host
// clock on real hardware. It wraps every 2^32 / 60e6 = 71.6 s. Depth and video share the one clock, so one unwrapper
// serves both streams: each new value is taken as the nearest one, forwards or backwards, to the previous value (a
// signed 32-bit difference), which is right as long as consecutive frames are less than 35.8 s apart.
#include <cstdint>

namespace stereorig::devices::freenect {

constexpr double kClockTicksPerSecond = 60e6;

class DeviceClock {
 public:
  // Forget the history (a new Start): the next value counts from its raw tick count.
  void Reset() { started_ = false; }
  // Raw 32-bit ticks -> seconds, wrap-arounds added.
  double Seconds(std::uint32_t raw) {
    if (!started_) {
      ticks_ = raw;
      started_ = true;
    } else {
      ticks_ += static_cast<std::int32_t>(raw - static_cast<std::uint32_t>(ticks_));
    }
    return static_cast<double>(ticks_) / kClockTicksPerSecond;
  }

 private:
  bool started_ = false;
  std::int64_t ticks_ = 0;
};

}  // namespace stereorig::devices::freenect
