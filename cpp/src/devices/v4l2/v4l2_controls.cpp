#include "devices/v4l2/v4l2_controls.h"

#include <linux/videodev2.h>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <set>

#include "devices/v4l2/v4l2_enumerate.h"
#include "stereorig/core/error.h"

namespace stereorig::devices::v4l2 {
namespace {

struct KnownControl {
  std::uint32_t id;
  const char* name;
};
// Stable names for the controls calibration and capture code touch; the same on every driver.
constexpr KnownControl kKnown[] = {
    {V4L2_CID_EXPOSURE_ABSOLUTE, "exposure"},
    {V4L2_CID_EXPOSURE_AUTO, "auto_exposure"},
    {V4L2_CID_EXPOSURE_AUTO_PRIORITY, "exposure_auto_priority"},
    {V4L2_CID_EXPOSURE, "exposure_raw"},
    {V4L2_CID_GAIN, "gain"},
    {V4L2_CID_AUTOGAIN, "auto_gain"},
    {V4L2_CID_WHITE_BALANCE_TEMPERATURE, "white_balance"},
    {V4L2_CID_AUTO_WHITE_BALANCE, "auto_white_balance"},
    {V4L2_CID_FOCUS_ABSOLUTE, "focus"},
    {V4L2_CID_FOCUS_AUTO, "auto_focus"},
    {V4L2_CID_BRIGHTNESS, "brightness"},
    {V4L2_CID_CONTRAST, "contrast"},
    {V4L2_CID_SATURATION, "saturation"},
    {V4L2_CID_HUE, "hue"},
    {V4L2_CID_GAMMA, "gamma"},
    {V4L2_CID_SHARPNESS, "sharpness"},
    {V4L2_CID_POWER_LINE_FREQUENCY, "power_line_frequency"},
    {V4L2_CID_BACKLIGHT_COMPENSATION, "backlight_compensation"},
    {V4L2_CID_ZOOM_ABSOLUTE, "zoom"},
    {V4L2_CID_PAN_ABSOLUTE, "pan"},
    {V4L2_CID_TILT_ABSOLUTE, "tilt"},
};

const char* TypeName(std::uint32_t type) {
  switch (type) {
    case V4L2_CTRL_TYPE_INTEGER: return "integer";
    case V4L2_CTRL_TYPE_BOOLEAN: return "boolean";
    case V4L2_CTRL_TYPE_MENU: return "menu";
    case V4L2_CTRL_TYPE_INTEGER_MENU: return "integer menu";
    case V4L2_CTRL_TYPE_INTEGER64: return "integer64";
    case V4L2_CTRL_TYPE_BUTTON: return "button (write any value to press it)";
    default: return "?";
  }
}

bool Supported(const v4l2_query_ext_ctrl& q) {
  if (q.flags & V4L2_CTRL_FLAG_DISABLED) return false;
  if (q.nr_of_dims != 0) return false;  // arrays and compound controls
  switch (q.type) {
    case V4L2_CTRL_TYPE_INTEGER:
    case V4L2_CTRL_TYPE_BOOLEAN:
    case V4L2_CTRL_TYPE_MENU:
    case V4L2_CTRL_TYPE_INTEGER_MENU:
    case V4L2_CTRL_TYPE_INTEGER64:
    case V4L2_CTRL_TYPE_BUTTON: return true;
    default: return false;
  }
}

std::string MenuText(int fd, const v4l2_query_ext_ctrl& q) {
  std::string out;
  for (std::int64_t i = q.minimum; i <= q.maximum && i - q.minimum < 256; ++i) {
    v4l2_querymenu m{};
    m.id = q.id;
    m.index = static_cast<std::uint32_t>(i);
    if (Xioctl(fd, VIDIOC_QUERYMENU, &m) != 0) continue;  // gaps in a menu are allowed
    out += (out.empty() ? "" : ", ") + std::to_string(i) + " = ";
    if (q.type == V4L2_CTRL_TYPE_MENU)
      out += std::string(reinterpret_cast<const char*>(m.name),
                         strnlen(reinterpret_cast<const char*>(m.name), sizeof m.name));
    else
      out += std::to_string(static_cast<long long>(m.value));
  }
  return out;
}

std::string Errno() { return std::strerror(errno); }

}  // namespace

std::string SnakeCase(const std::string& name) {
  std::string out;
  for (char c : name) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u))
      out += static_cast<char>(std::tolower(u));
    else if (!out.empty() && out.back() != '_')
      out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out.empty() ? "control" : out;
}

std::vector<Control> EnumerateControls(int fd) {
  std::vector<Control> out;
  std::set<std::string> names;
  v4l2_query_ext_ctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL | V4L2_CTRL_FLAG_NEXT_COMPOUND;
  while (Xioctl(fd, VIDIOC_QUERY_EXT_CTRL, &q) == 0) {
    const std::uint32_t id = q.id;
    if (Supported(q)) {
      Control c;
      c.id = id;
      c.type = q.type;
      c.flags = q.flags;
      const std::string driver_name(q.name, strnlen(q.name, sizeof q.name));
      std::string name;
      for (const KnownControl& k : kKnown)
        if (k.id == id) name = k.name;
      if (name.empty()) name = SnakeCase(driver_name);
      for (int n = 2; names.count(name); ++n) name = SnakeCase(driver_name) + "_" + std::to_string(n);
      names.insert(name);
      c.info.name = name;
      const bool button = q.type == V4L2_CTRL_TYPE_BUTTON;
      c.info.minimum = button ? 0 : static_cast<double>(q.minimum);
      c.info.maximum = button ? 1 : static_cast<double>(q.maximum);
      c.info.step = button ? 1 : static_cast<double>(q.step ? q.step : 1);
      c.info.default_value = button ? 0 : static_cast<double>(q.default_value);
      c.info.read_only = (q.flags & V4L2_CTRL_FLAG_READ_ONLY) != 0;
      std::string d = driver_name + " (" + TypeName(q.type) + ")";
      if (q.type == V4L2_CTRL_TYPE_MENU || q.type == V4L2_CTRL_TYPE_INTEGER_MENU) d += ": " + MenuText(fd, q);
      if (q.flags & V4L2_CTRL_FLAG_INACTIVE) d += "; inactive now (an auto mode controls it)";
      if (q.flags & V4L2_CTRL_FLAG_GRABBED) d += "; cannot change while streaming";
      c.info.description = d;
      out.push_back(c);
    }
    q = v4l2_query_ext_ctrl{};
    q.id = id | V4L2_CTRL_FLAG_NEXT_CTRL | V4L2_CTRL_FLAG_NEXT_COMPOUND;
  }
  return out;
}

double ReadControl(int fd, const Control& control, const std::string& uri) {
  if (control.type == V4L2_CTRL_TYPE_BUTTON)
    throw InvalidArgument("control: '" + control.info.name + "' of " + uri + " is a button and has no value");
  v4l2_ext_control c{};
  c.id = control.id;
  v4l2_ext_controls cs{};
  cs.which = V4L2_CTRL_WHICH_CUR_VAL;
  cs.count = 1;
  cs.controls = &c;
  if (Xioctl(fd, VIDIOC_G_EXT_CTRLS, &cs) != 0)
    throw DeviceError(uri + ": cannot read control '" + control.info.name + "': " + Errno());
  return control.type == V4L2_CTRL_TYPE_INTEGER64 ? static_cast<double>(c.value64) : static_cast<double>(c.value);
}

void WriteControl(int fd, const Control& control, double value, const std::string& uri) {
  const ControlInfo& info = control.info;
  if (info.read_only) throw InvalidArgument("control: '" + info.name + "' of " + uri + " is read-only");
  Require(std::isfinite(value) && value >= info.minimum && value <= info.maximum && value == std::floor(value), "value",
          "an integer " + info.name + " between " + std::to_string(static_cast<long long>(info.minimum)) + " and " +
              std::to_string(static_cast<long long>(info.maximum)) + ", got " + std::to_string(value));
  v4l2_ext_control c{};
  c.id = control.id;
  if (control.type == V4L2_CTRL_TYPE_INTEGER64)
    c.value64 = static_cast<std::int64_t>(value);
  else
    c.value = static_cast<std::int32_t>(value);
  v4l2_ext_controls cs{};
  cs.which = V4L2_CTRL_WHICH_CUR_VAL;
  cs.count = 1;
  cs.controls = &c;
  if (Xioctl(fd, VIDIOC_S_EXT_CTRLS, &cs) == 0) return;
  const int err = errno;
  std::string why = std::strerror(err);
  if (err == EBUSY) why += " (it cannot change while streaming)";
  if (err == EACCES) why += " (inactive: turn its auto mode off first, e.g. auto_exposure = 1 for manual)";
  if (err == ERANGE || err == EINVAL)
    throw InvalidArgument("control: the driver refused " + info.name + " = " + std::to_string(value) + " on " + uri +
                          ": " + why);
  throw DeviceError(uri + ": cannot set control '" + info.name + "': " + why);
}

}  // namespace stereorig::devices::v4l2
