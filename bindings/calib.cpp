// Python bindings of the calib layer: camera calibration (the facade is python/stereorig/calibration.py).
#include <pybind11/stl.h>

#include "arrays.h"
#include "modules.h"
#include "stereorig/calib/calibrate.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/core/error.h"

namespace stereorig::py_bindings {
namespace {

template <int K>
std::vector<std::vector<Eigen::Matrix<double, K, 1>>> AsViews(py::handle obj, const char* name) {
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
    throw py::type_error(std::string(name) + ": expected a list of (N, " + std::to_string(K) +
                         ") arrays, one per view");
  std::vector<std::vector<Eigen::Matrix<double, K, 1>>> views;
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
  for (std::size_t v = 0; v < seq.size(); ++v) {
    const std::string item = std::string(name) + "[" + std::to_string(v) + "]";
    const DoubleArray a = AsPoints(seq[v], item.c_str(), K);
    const std::size_t n = a.ndim() == 1 ? 1 : static_cast<std::size_t>(a.shape(0));
    std::vector<Eigen::Matrix<double, K, 1>> pts(n);
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < K; ++k) pts[i](k) = a.data()[i * K + static_cast<std::size_t>(k)];
    views.push_back(std::move(pts));
  }
  return views;
}

RobustLoss ParseLoss(const std::string& name) {
  if (name.empty() || name == "none" || name == "linear") return RobustLoss::kNone;
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  throw InvalidArgument("loss: expected 'huber', 'cauchy' or None, got '" + name + "'");
}

}  // namespace

namespace {

// The options that choose which parameters are estimated: shared by calibrate_camera and check_calibrate_options.
CalibrateOptions ParameterOptions(const std::string& model, bool fix_principal_point, bool fix_aspect_ratio,
                                  bool zero_tangent_dist, int num_radial, const std::vector<std::string>& fixed) {
  CalibrateOptions o;
  o.model = ParseModelName(model);
  o.fix_principal_point = fix_principal_point;
  o.fix_aspect_ratio = fix_aspect_ratio;
  o.zero_tangent_dist = zero_tangent_dist;
  o.num_radial = num_radial;
  o.fixed = fixed;
  return o;
}

}  // namespace

void init_calib(py::module_& m) {
  py::class_<CameraCalibrationResult>(
      m, "CameraCalibrationResult", "Raw result of stereorig._core.calibrate_camera; use stereorig.CameraCalibration.")
      .def_readonly("camera", &CameraCalibrationResult::camera)
      .def_readonly("rms", &CameraCalibrationResult::rms)
      .def_property_readonly("per_view_rms",
                             [](const CameraCalibrationResult& r) {
                               return py::array_t<double>(r.per_view_rms.size(), r.per_view_rms.data());
                             })
      .def_property_readonly("residuals",
                             [](const CameraCalibrationResult& r) {
                               std::vector<py::array_t<double>> out;
                               for (const auto& view : r.residuals) {
                                 py::array_t<double> a({static_cast<py::ssize_t>(view.size()), py::ssize_t(2)});
                                 double* d = a.mutable_data();
                                 for (std::size_t i = 0; i < view.size(); ++i) {
                                   d[2 * i] = view[i].x();
                                   d[2 * i + 1] = view[i].y();
                                 }
                                 out.push_back(a);
                               }
                               return out;
                             })
      .def_property_readonly("inliers",
                             [](const CameraCalibrationResult& r) {
                               std::vector<py::array_t<bool>> out;
                               for (const auto& view : r.inliers) {
                                 py::array_t<bool> a(static_cast<py::ssize_t>(view.size()));
                                 bool* d = a.mutable_data();
                                 for (std::size_t i = 0; i < view.size(); ++i) d[i] = view[i];
                                 out.push_back(a);
                               }
                               return out;
                             })
      .def_property_readonly("rvecs",
                             [](const CameraCalibrationResult& r) {
                               Eigen::MatrixXd m(static_cast<Eigen::Index>(r.cam_from_board.size()), 3);
                               for (std::size_t v = 0; v < r.cam_from_board.size(); ++v)
                                 m.row(static_cast<Eigen::Index>(v)) =
                                     MatrixToRodrigues(r.cam_from_board[v].R).transpose();
                               return ToNumpy(m);
                             })
      .def_property_readonly("tvecs",
                             [](const CameraCalibrationResult& r) {
                               Eigen::MatrixXd m(static_cast<Eigen::Index>(r.cam_from_board.size()), 3);
                               for (std::size_t v = 0; v < r.cam_from_board.size(); ++v)
                                 m.row(static_cast<Eigen::Index>(v)) = r.cam_from_board[v].t.transpose();
                               return ToNumpy(m);
                             })
      .def_readonly("cam_from_board", &CameraCalibrationResult::cam_from_board)
      .def_property_readonly("rejected",
                             [](const CameraCalibrationResult& r) {
                               std::vector<std::tuple<int, int, double>> out;
                               for (const auto& c : r.rejected) out.emplace_back(c.view, c.index, c.residual);
                               return out;
                             })
      .def_readonly("param_names", &CameraCalibrationResult::param_names)
      .def_property_readonly("covariance", [](const CameraCalibrationResult& r) { return ToNumpy(r.covariance); })
      .def_property_readonly("std", [](const CameraCalibrationResult& r) { return ToNumpy(r.std); })
      .def_property_readonly("pose_std", [](const CameraCalibrationResult& r) { return ToNumpy(r.pose_std); })
      .def_readonly("free", &CameraCalibrationResult::free)
      .def_readonly("sigma", &CameraCalibrationResult::sigma)
      .def_readonly("iterations", &CameraCalibrationResult::iterations)
      .def_readonly("principal_point_assumed", &CameraCalibrationResult::principal_point_assumed);

  m.def(
      "calibrate_camera",
      [](py::handle object_points, py::handle image_points, py::handle image_size, const std::string& model,
         bool fix_principal_point, bool fix_aspect_ratio, bool zero_tangent_dist, int num_radial,
         const std::vector<std::string>& fixed, std::optional<CameraModel> initial, const std::string& loss,
         double loss_scale, double reject_outliers, int max_iterations) {
        const auto X = AsViews<3>(object_points, "object_points");
        const auto uv = AsViews<2>(image_points, "image_points");
        const cv::Size size = AsSize(image_size, "image_size");
        CalibrateOptions o =
            ParameterOptions(model, fix_principal_point, fix_aspect_ratio, zero_tangent_dist, num_radial, fixed);
        o.initial = std::move(initial);
        o.loss = ParseLoss(loss);
        o.loss_scale = loss_scale;
        o.reject_outliers = reject_outliers;
        o.max_iterations = max_iterations;
        py::gil_scoped_release release;
        return CalibrateCamera(X, uv, size.width, size.height, o);
      },
      py::arg("object_points"), py::arg("image_points"), py::arg("image_size"), py::arg("model") = "plumb_bob",
      py::arg("fix_principal_point") = false, py::arg("fix_aspect_ratio") = false, py::arg("zero_tangent_dist") = false,
      py::arg("num_radial") = -1, py::arg("fixed") = std::vector<std::string>{}, py::arg("initial") = py::none(),
      py::arg("loss") = "", py::arg("loss_scale") = 1.0, py::arg("reject_outliers") = 0.0,
      py::arg("max_iterations") = 200,
      "Raw calibration (points are copied into C++); stereorig.calibrate_camera is the documented entry point.");

  m.def(
      "check_calibrate_options",
      [](const std::string& model, bool fix_principal_point, bool fix_aspect_ratio, bool zero_tangent_dist,
         int num_radial, const std::vector<std::string>& fixed) {
        CheckCalibrateOptions(
            ParameterOptions(model, fix_principal_point, fix_aspect_ratio, zero_tangent_dist, num_radial, fixed));
      },
      py::arg("model") = "plumb_bob", py::arg("fix_principal_point") = false, py::arg("fix_aspect_ratio") = false,
      py::arg("zero_tangent_dist") = false, py::arg("num_radial") = -1, py::arg("fixed") = std::vector<std::string>{},
      "Raises what calibrate_camera would for these options, before any image is read.");

  m.def(
      "projection_uncertainty",
      [](const CameraCalibrationResult& r, py::handle pixels) {
        bool single;
        DoubleArray in = AsPoints(pixels, "pixels", 2, &single);
        const std::size_t n = single ? 1 : static_cast<std::size_t>(in.shape(0));
        std::vector<double> s;
        {
          py::gil_scoped_release release;
          s = ProjectionUncertainty(r, in.data(), n);
        }
        return py::array_t<double>(s.size(), s.data());
      },
      py::arg("result"), py::arg("pixels"));

  m.def(
      "parameter_names", [](const std::string& model) { return ParameterNames(ParseModelName(model)); },
      py::arg("model"), "Names of a model's parameters in CameraModel.params order.");
}

}  // namespace stereorig::py_bindings
