// Python bindings of cpp/src/image: image files in RGB order.
#include "arrays.h"
#include "modules.h"
#include "stereorig/image/image_io.h"

namespace stereorig::py_bindings {

void init_image(py::module_& m) {
  m.def(
      "imread",
      [](const std::string& path, const std::string& mode) {
        ImreadMode md;
        if (mode == "unchanged")
          md = ImreadMode::kUnchanged;
        else if (mode == "gray" || mode == "grey")
          md = ImreadMode::kGray;
        else if (mode == "color" || mode == "colour" || mode == "rgb")
          md = ImreadMode::kColor;
        else
          throw py::value_error("mode: expected 'unchanged', 'gray' or 'color', got '" + mode + "'");
        cv::Mat img;
        {
          py::gil_scoped_release release;
          img = ImRead(path, md);
        }
        return ToArray(img);
      },
      py::arg("path"), py::arg("mode") = "unchanged",
      "Image as numpy: (H, W) grey or (H, W, 3) RGB, uint8 or uint16 as stored. mode: 'unchanged', 'gray', 'color'.");
  m.def(
      "imwrite",
      [](const std::string& path, py::handle image) {
        py::object keep;
        cv::Mat img = AsImage(image, "image", &keep);
        py::gil_scoped_release release;
        ImWrite(path, img);
      },
      py::arg("path"), py::arg("image"), "Writes a grey, RGB or RGBA uint8/uint16 image; format from the extension.");
}

}  // namespace stereorig::py_bindings
