// Python bindings of calibration targets and corner detection (calib layer).
#include <pybind11/stl.h>

#include <charconv>
#include <string>

#include "arrays.h"
#include "modules.h"
#include "stereorig/calib/board_plane_refine.h"
#include "stereorig/calib/detect.h"
#include "stereorig/calib/target.h"
#include "stereorig/core/error.h"

namespace stereorig::py_bindings {
namespace {

py::array_t<double> PointsToNumpy(const std::vector<Eigen::Vector2d>& pts) {
  py::array_t<double> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t(2)});
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    d[2 * i] = pts[i].x();
    d[2 * i + 1] = pts[i].y();
  }
  return a;
}

py::array_t<double> Points3ToNumpy(const std::vector<Eigen::Vector3d>& pts) {
  py::array_t<double> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t(3)});
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (int k = 0; k < 3; ++k) d[3 * i + static_cast<std::size_t>(k)] = pts[i](k);
  return a;
}

}  // namespace

void init_calib_detect(py::module_& m) {
  py::enum_<TargetKind>(m, "TargetKind")
      .value("chessboard", TargetKind::kChessboard)
      .value("charuco", TargetKind::kCharuco);

  py::class_<Target>(m, "Target", "Board geometry; build it with stereorig.Chessboard / stereorig.Charuco.")
      .def_static("chessboard", &Target::Chessboard, py::arg("cols"), py::arg("rows"), py::arg("square"))
      .def_static("charuco", &Target::Charuco, py::arg("squares_x"), py::arg("squares_y"), py::arg("square"),
                  py::arg("marker"), py::arg("dictionary") = "DICT_4X4_50")
      .def_readonly("kind", &Target::kind)
      .def_readonly("cols", &Target::cols)
      .def_readonly("rows", &Target::rows)
      .def_readonly("square", &Target::square)
      .def_readonly("squares_x", &Target::squares_x)
      .def_readonly("squares_y", &Target::squares_y)
      .def_readonly("marker", &Target::marker)
      .def_readonly("dictionary", &Target::dictionary)
      .def_property_readonly("grid_size", [](const Target& t) { return std::make_tuple(t.GridCols(), t.GridRows()); })
      .def_property_readonly("object_points", [](const Target& t) { return Points3ToNumpy(t.ObjectPoints()); })
      .def(
          "object_points_of",
          [](const Target& t, const std::vector<int>& ids) { return Points3ToNumpy(t.ObjectPoints(ids)); },
          py::arg("ids"))
      .def("__repr__", [](const Target& t) {
        const auto shortest = [](double v) {  // the shortest text that reads back as v (0.025, not 0.0250...01)
          char buffer[32];
          const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
          return std::string(buffer, end);
        };
        if (t.kind == TargetKind::kChessboard) {
          return "Chessboard(" + std::to_string(t.cols) + ", " + std::to_string(t.rows) + ", " + shortest(t.square) +
                 ")";
        }
        return "Charuco(" + std::to_string(t.squares_x) + ", " + std::to_string(t.squares_y) + ", " +
               shortest(t.square) + ", " + shortest(t.marker) + ", '" + t.dictionary + "')";
      });

  py::class_<Detection>(m, "Detection",
                        "Corners of one image: .points (N, 2) px, .ids into the target's object points.")
      .def_readonly("found", &Detection::found)
      .def_property_readonly("points", [](const Detection& d) { return PointsToNumpy(d.points); })
      .def_property_readonly("ids", [](const Detection& d) { return py::array_t<int>(d.ids.size(), d.ids.data()); })
      .def_property_readonly("sigma",
                             [](const Detection& d) { return py::array_t<double>(d.sigma.size(), d.sigma.data()); })
      .def_readonly("method", &Detection::method)
      .def_readonly("message", &Detection::message)
      .def_readonly("grid_residual", &Detection::grid_residual)
      .def("__repr__", [](const Detection& d) {
        return "Detection(found=" + std::string(d.found ? "True" : "False") +
               ", corners=" + std::to_string(d.points.size()) + ", method='" + d.method + "'" +
               (d.message.empty() ? "" : ", message='" + d.message + "'") + ")";
      });

  auto options = [](bool refine, double window_fraction) {
    DetectOptions o;
    o.refine = refine;
    Require(window_fraction > 0 && window_fraction <= 1.5, "window_fraction",
            "a fraction of the square side in (0, 1.5]");
    o.window_fraction = window_fraction;
    return o;
  };

  m.def(
      "detect",
      [options](py::handle image, const Target& target, bool refine, double window_fraction, int max_search_side) {
        py::object keep;
        const cv::Mat mat = AsImage(image, "image", &keep);
        DetectOptions o = options(refine, window_fraction);
        o.max_search_side = max_search_side;
        py::gil_scoped_release release;
        return Detect(mat, target, o);
      },
      py::arg("image"), py::arg("target"), py::arg("refine") = true, py::arg("window_fraction") = 0.7,
      py::arg("max_search_side") = DetectOptions{}.max_search_side);

  m.def(
      "detect_many",
      [options](py::handle images, const Target& target, bool refine, double window_fraction, int threads) {
        if (!py::isinstance<py::sequence>(images))
          throw py::type_error("images: expected a list of images (numpy arrays)");
        const py::sequence seq = py::reinterpret_borrow<py::sequence>(images);
        std::vector<py::object> keep(seq.size());
        std::vector<cv::Mat> mats;
        for (std::size_t i = 0; i < seq.size(); ++i) {
          const std::string name = "images[" + std::to_string(i) + "]";
          mats.push_back(AsImage(seq[i], name.c_str(), &keep[i]));
        }
        Require(threads >= 0, "threads", "0 (all cores) or a positive count");
        const DetectOptions o = options(refine, window_fraction);
        py::gil_scoped_release release;
        return DetectMany(mats, target, o, threads);
      },
      py::arg("images"), py::arg("target"), py::arg("refine") = true, py::arg("window_fraction") = 0.7,
      py::arg("threads") = 0);

  m.def(
      "refine_in_board_plane",
      [options](py::handle image, const CameraModel& camera, const Rigid3d& cam_from_board, const Target& target,
                const std::vector<int>& ids, py::handle points, double window_fraction) {
        py::object keep;
        const cv::Mat mat = AsImage(image, "image", &keep);
        const DoubleArray in = AsPoints(points, "points", 2);
        std::vector<Eigen::Vector2d> pts(static_cast<std::size_t>(in.shape(0)));
        for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = Eigen::Vector2d(in.data()[2 * i], in.data()[2 * i + 1]);
        const DetectOptions o = options(true, window_fraction);
        {
          py::gil_scoped_release release;
          RefineInBoardPlane(mat, camera, cam_from_board, target, ids, pts, o);
        }
        return PointsToNumpy(pts);
      },
      py::arg("image"), py::arg("camera"), py::arg("cam_from_board"), py::arg("target"), py::arg("ids"),
      py::arg("points"), py::arg("window_fraction") = 0.7,
      "Corners re-localized in a fronto-parallel, undistorted resampling of the board (Datta et al. 2009).");
}

}  // namespace stereorig::py_bindings
