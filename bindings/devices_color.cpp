// Colour utilities for camera images, through OpenCV: demosaic of the four Bayer layouts, RGB to grey and to
// HSV in the lecture's convention (H in degrees [0, 360), S and V in [0, 1]). The V4L2 backend decodes with
// the same OpenCV calls (cpp/src/devices/v4l2/v4l2_decode.cpp).
#include <cctype>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "arrays.h"
#include "modules.h"

namespace stereorig::py_bindings {
namespace {

// The 2x2 block at the image's top-left, row by row ("rggb": R G / G B). OpenCV names a conversion by the
// pixels at (1, 1) and (1, 2), the "opposite" block.
int BayerCode(std::string pattern) {
  if (pattern.rfind("bayer_", 0) == 0) pattern = pattern.substr(6);
  for (char& c : pattern) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (pattern == "rggb") return cv::COLOR_BayerBG2RGB;
  if (pattern == "bggr") return cv::COLOR_BayerRG2RGB;
  if (pattern == "grbg") return cv::COLOR_BayerGB2RGB;
  if (pattern == "gbrg") return cv::COLOR_BayerGR2RGB;
  throw py::value_error(
      "pattern: expected 'rggb', 'bggr', 'grbg' or 'gbrg' (the top-left 2x2 block, row by row), "
      "got '" +
      pattern + "'");
}

std::string Shape(const cv::Mat& m) {
  return "(" + std::to_string(m.rows) + ", " + std::to_string(m.cols) + ", " + std::to_string(m.channels()) + ")";
}

cv::Mat Rgb(py::handle image, py::object* keep) {
  cv::Mat rgb = AsImage(image, "rgb", keep);
  if (rgb.channels() != 3) throw py::value_error("rgb: expected shape (H, W, 3), got channels " + Shape(rgb));
  return rgb;
}

}  // namespace

void init_devices_color(py::module_& m) {
  m.def(
      "_demosaic",
      [](py::handle raw, const std::string& pattern) {
        const int code = BayerCode(pattern);
        py::object keep;
        const cv::Mat mosaic = AsImage(raw, "raw", &keep);
        if (mosaic.channels() != 1 || mosaic.depth() == CV_32F)
          throw py::value_error("raw: expected a (H, W) uint8 or uint16 Bayer mosaic, got " + Shape(mosaic) +
                                (mosaic.depth() == CV_32F ? " float32" : ""));
        if (mosaic.rows < 2 || mosaic.cols < 2)
          throw py::value_error("raw: a Bayer mosaic needs at least 2x2 pixels, got " + Shape(mosaic));
        cv::Mat rgb;
        {
          py::gil_scoped_release release;
          cv::cvtColor(mosaic, rgb, code);
        }
        return ToArray(rgb);
      },
      py::arg("raw"), py::arg("pattern"));
  m.def(
      "_rgb_to_grey",
      [](py::handle image) {
        py::object keep;
        const cv::Mat rgb = Rgb(image, &keep);
        cv::Mat grey;
        {
          py::gil_scoped_release release;
          cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
        }
        return ToArray(grey);
      },
      py::arg("rgb"));
  m.def(
      "_rgb_to_hsv",
      [](py::handle image) {
        py::object keep;
        const cv::Mat rgb = Rgb(image, &keep);
        cv::Mat hsv;
        {
          py::gil_scoped_release release;
          cv::Mat unit;
          const double scale = rgb.depth() == CV_8U ? 1.0 / 255 : rgb.depth() == CV_16U ? 1.0 / 65535 : 1.0;
          rgb.convertTo(unit, CV_32F, scale);
          cv::cvtColor(unit, hsv, cv::COLOR_RGB2HSV);  // float: H in degrees, S and V in [0, 1]
          // H can round to exactly 360 for hues just below red; the convention is [0, 360).
          for (int r = 0; r < hsv.rows; ++r) {
            cv::Vec3f* p = hsv.ptr<cv::Vec3f>(r);
            for (int x = 0; x < hsv.cols; ++x)
              if (p[x][0] >= 360.f) p[x][0] -= 360.f;
          }
        }
        return ToArray(hsv);
      },
      py::arg("rgb"));
}

}  // namespace stereorig::py_bindings
