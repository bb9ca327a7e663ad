// Python bindings of the image layer's color conversions (stereorig/image/color.h): demosaic of the four Bayer
// layouts, RGB to gray and to HSV in degrees. The wrappers in python/stereorig/color.py document them.
#include <string>

#include "arrays.h"
#include "modules.h"
#include "stereorig/image/color.h"

namespace stereorig::py_bindings {
namespace {

constexpr ImageSpec kMosaic{kImageU8 | kImageU16, kOneChannel};
constexpr ImageSpec kRgb{kImageU8 | kImageU16 | kImageF32, 1u << 3};

}  // namespace

void init_devices_color(py::module_& m) {
  m.def(
      "_demosaic",
      [](py::handle raw, const std::string& pattern) {
        const BayerPattern p = ParseBayerPattern(pattern);
        py::object keep;
        const cv::Mat mosaic = AsImage(raw, "raw", &keep, kMosaic);
        cv::Mat rgb;
        {
          py::gil_scoped_release release;
          rgb = Demosaic(mosaic, p);
        }
        return ToArray(rgb);
      },
      py::arg("raw"), py::arg("pattern"));
  m.def(
      "_rgb_to_gray",
      [](py::handle image) {
        py::object keep;
        const cv::Mat rgb = AsImage(image, "rgb", &keep, kRgb);
        cv::Mat gray;
        {
          py::gil_scoped_release release;
          gray = RgbToGray(rgb);
        }
        return ToArray(gray);
      },
      py::arg("rgb"));
  m.def(
      "_rgb_to_hsv",
      [](py::handle image) {
        py::object keep;
        const cv::Mat rgb = AsImage(image, "rgb", &keep, kRgb);
        cv::Mat hsv;
        {
          py::gil_scoped_release release;
          hsv = RgbToHsv(rgb);
        }
        return ToArray(hsv);
      },
      py::arg("rgb"));
}

}  // namespace stereorig::py_bindings
