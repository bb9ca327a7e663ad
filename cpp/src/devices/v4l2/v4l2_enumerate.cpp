#include "devices/v4l2/v4l2_enumerate.h"

#include <dirent.h>
#include <sys/ioctl.h>
#include <algorithm>
#include <cerrno>
#include <cstring>

#include "devices/v4l2/v4l2_formats.h"

namespace stereorig::devices::v4l2 {
namespace {

struct Size {
  std::uint32_t width, height;
};
struct Interval {
  std::uint32_t num, den;
};

constexpr Size kCommonSizes[] = {{160, 120},  {320, 240},  {640, 480},  {800, 600},
                                 {1024, 768}, {1280, 720}, {1280, 960}, {1920, 1080}};
constexpr std::uint32_t kCommonRates[] = {60, 30, 25, 15};

std::string Text(const std::uint8_t* s, std::size_t n) {
  return std::string(reinterpret_cast<const char*>(s), strnlen(reinterpret_cast<const char*>(s), n));
}

std::vector<Size> FrameSizes(int fd, std::uint32_t fourcc) {
  std::vector<Size> sizes;
  v4l2_frmsizeenum e{};
  e.pixel_format = fourcc;
  for (e.index = 0; Xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &e) == 0; ++e.index) {
    if (e.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
      sizes.push_back({e.discrete.width, e.discrete.height});
      continue;
    }
    const v4l2_frmsize_stepwise& s = e.stepwise;
    const std::uint32_t sw = std::max<std::uint32_t>(1, s.step_width), sh = std::max<std::uint32_t>(1, s.step_height);
    sizes.push_back({s.min_width, s.min_height});
    for (const Size& c : kCommonSizes)
      if (c.width > s.min_width && c.width < s.max_width && c.height > s.min_height && c.height < s.max_height &&
          (c.width - s.min_width) % sw == 0 && (c.height - s.min_height) % sh == 0)
        sizes.push_back(c);
    sizes.push_back({s.max_width, s.max_height});
    break;  // a stepwise or continuous range is the only entry
  }
  return sizes;
}

std::vector<Interval> FrameIntervals(int fd, std::uint32_t fourcc, const Size& size) {
  std::vector<Interval> out;
  v4l2_frmivalenum e{};
  e.pixel_format = fourcc;
  e.width = size.width;
  e.height = size.height;
  for (e.index = 0; Xioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &e) == 0; ++e.index) {
    if (e.type == V4L2_FRMIVAL_TYPE_DISCRETE) {
      if (e.discrete.numerator && e.discrete.denominator) out.push_back({e.discrete.numerator, e.discrete.denominator});
      continue;
    }
    const v4l2_fract lo = e.stepwise.min, hi = e.stepwise.max;  // shortest and longest interval
    if (lo.numerator && lo.denominator) out.push_back({lo.numerator, lo.denominator});
    const double fastest = lo.numerator ? double(lo.denominator) / lo.numerator : 0;
    const double slowest = hi.numerator ? double(hi.denominator) / hi.numerator : 0;
    for (std::uint32_t r : kCommonRates)
      if (r < fastest && r > slowest) out.push_back({1, r});
    if (hi.numerator && hi.denominator) out.push_back({hi.numerator, hi.denominator});
    break;
  }
  return out;
}

}  // namespace

int Xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

bool QueryCapabilities(int fd, Capabilities* caps) {
  v4l2_capability cap{};
  if (Xioctl(fd, VIDIOC_QUERYCAP, &cap) != 0) return false;
  caps->driver = Text(cap.driver, sizeof cap.driver);
  caps->card = Text(cap.card, sizeof cap.card);
  caps->bus_info = Text(cap.bus_info, sizeof cap.bus_info);
  caps->version = cap.version;
  caps->device_caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  caps->capture = (caps->device_caps & V4L2_CAP_VIDEO_CAPTURE) && (caps->device_caps & V4L2_CAP_STREAMING);
  return true;
}

std::vector<NativeMode> EnumerateModes(int fd) {
  std::vector<NativeMode> modes;
  bool has_rgb24 = false;
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  std::vector<std::uint32_t> fourccs;
  for (desc.index = 0; Xioctl(fd, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index) {
    if (!FromFourcc(desc.pixelformat)) continue;
    fourccs.push_back(desc.pixelformat);
    has_rgb24 |= desc.pixelformat == V4L2_PIX_FMT_RGB24;
  }
  for (std::uint32_t fourcc : fourccs) {
    const NativeFormat native = *FromFourcc(fourcc);
    for (const Size& size : FrameSizes(fd, fourcc)) {
      std::vector<Interval> intervals = FrameIntervals(fd, fourcc, size);
      // Fastest first (vivid lists slowest first, UVC fastest first), so a request without fps gets the fastest.
      std::stable_sort(intervals.begin(), intervals.end(), [](const Interval& a, const Interval& b) {
        return std::uint64_t(a.num) * b.den < std::uint64_t(b.num) * a.den;
      });
      if (intervals.empty()) intervals.push_back({0, 0});  // the driver lists no rates
      for (const Interval& iv : intervals) {
        NativeMode m;
        m.native = native;
        m.fourcc = fourcc;
        m.interval_num = iv.num;
        m.interval_den = iv.den;
        m.mode.width = static_cast<int>(size.width);
        m.mode.height = static_cast<int>(size.height);
        m.mode.fps = iv.num ? static_cast<double>(iv.den) / iv.num : 0.0;
        m.mode.format = ModeFormat(native);
        m.listed = !(native == NativeFormat::kBgr24 && has_rgb24);  // would list as the same rgb888 modes
        modes.push_back(m);
      }
    }
  }
  return modes;
}

std::vector<std::string> UndecodableFormats(int fd) {
  std::vector<std::string> names;
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (desc.index = 0; Xioctl(fd, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index)
    if (!FromFourcc(desc.pixelformat)) names.push_back(FourccName(desc.pixelformat));
  return names;
}

const NativeMode& DefaultMode(const std::vector<NativeMode>& modes) {
  for (const NativeMode& m : modes)
    if (m.listed && m.mode.width == 640 && m.mode.height == 480 && m.native == NativeFormat::kYuyv) return m;
  for (const NativeMode& m : modes)
    if (m.listed && m.mode.width == 640 && m.mode.height == 480) return m;
  for (const NativeMode& m : modes)
    if (m.listed) return m;
  return modes.front();
}

std::vector<std::string> VideoNodes() {
  std::vector<std::pair<int, std::string>> found;
  if (DIR* dir = opendir("/dev")) {
    while (const dirent* e = readdir(dir)) {
      const std::string name = e->d_name;
      if (name.rfind("video", 0) != 0 || name.size() == 5) continue;
      const std::string digits = name.substr(5);
      if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
      found.emplace_back(std::stoi(digits), "/dev/" + name);
    }
    closedir(dir);
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

StreamType StreamOf(const std::vector<NativeMode>& modes) {
  const bool all_grey = !modes.empty() && std::all_of(modes.begin(), modes.end(), [](const NativeMode& m) {
    return m.native == NativeFormat::kGrey || m.native == NativeFormat::kY16;
  });
  return all_grey ? StreamType::kIr : StreamType::kColor;
}

DeviceInfo MakeDeviceInfo(const std::string& uri, const Capabilities& caps, const std::vector<NativeMode>& modes,
                          const NativeMode& default_mode) {
  DeviceInfo info;
  info.uri = uri;
  info.backend = "v4l2";
  info.name = caps.card;
  info.vendor = caps.driver;
  info.serial = caps.bus_info;
  StreamInfo s;
  s.type = StreamOf(modes);
  for (const NativeMode& m : modes)
    if (m.listed) s.modes.push_back(m.mode);
  s.default_mode = default_mode.mode;
  info.streams.push_back(s);
  return info;
}

}  // namespace stereorig::devices::v4l2
