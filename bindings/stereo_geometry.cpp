// Python bindings of two-view geometry: fundamental / essential matrices, relative pose, triangulation.
#include <pybind11/stl.h>

#include "arrays.h"
#include "modules.h"
#include "stereorig/core/error.h"
#include "stereorig/stereo/epipolar.h"
#include "stereorig/stereo/triangulate.h"

namespace stereorig::py_bindings {
namespace {

Points2d AsPoints2d(py::handle obj, const char* name) {
  const DoubleArray a = AsPoints(obj, name, 2);
  Points2d out(a.ndim() == 1 ? 1 : static_cast<std::size_t>(a.shape(0)));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Eigen::Vector2d(a.data()[2 * i], a.data()[2 * i + 1]);
  return out;
}

template <int K>
py::array_t<double> Rows(const std::vector<Eigen::Matrix<double, K, 1>>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(K)});
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < K; ++k) d[K * i + static_cast<std::size_t>(k)] = v[i](k);
  return a;
}

py::array_t<bool> Mask(const std::vector<std::uint8_t>& m) {
  py::array_t<bool> a(static_cast<py::ssize_t>(m.size()));
  for (std::size_t i = 0; i < m.size(); ++i) a.mutable_data()[i] = m[i] != 0;
  return a;
}

}  // namespace

void init_stereo_geometry(py::module_& m) {
  m.def(
      "find_fundamental",
      [](py::handle left, py::handle right, const std::string& method, double threshold, double confidence,
         int max_iterations, std::uint64_t seed) {
        const Points2d l = AsPoints2d(left, "left_points"), r = AsPoints2d(right, "right_points");
        Require(l.size() == r.size(), "right_points", "as many points as left_points");
        if (method == "8point") {
          Eigen::Matrix3d F;
          {
            py::gil_scoped_release release;
            F = FundamentalEightPoint(l, r);
          }
          return std::make_tuple(ToNumpy(F), Mask(std::vector<std::uint8_t>(l.size(), 1)));
        }
        Require(method == "ransac", "method", "'ransac' (LO-RANSAC, Sampson threshold) or '8point'");
        FundamentalRansacOptions o;
        o.threshold_px = threshold;
        o.confidence = confidence;
        o.max_iterations = max_iterations;
        o.seed = seed;
        FundamentalEstimate e;
        {
          py::gil_scoped_release release;
          e = FindFundamentalRansac(l, r, o);
        }
        return std::make_tuple(ToNumpy(e.F), Mask(e.inliers));
      },
      py::arg("left_points"), py::arg("right_points"), py::arg("method") = "ransac", py::arg("threshold") = 1.0,
      py::arg("confidence") = 0.999, py::arg("max_iterations") = 10000, py::arg("seed") = 0);
  m.def(
      "fundamental_seven_point",
      [](py::handle left, py::handle right) {
        std::vector<py::array_t<double>> out;
        for (const auto& F : FundamentalSevenPoint(AsPoints2d(left, "left_points"), AsPoints2d(right, "right_points")))
          out.push_back(ToNumpy(F));
        return out;
      },
      py::arg("left_points"), py::arg("right_points"));
  m.def(
      "sampson_distances",
      [](py::handle F, py::handle left, py::handle right) {
        const std::vector<double> d =
            SampsonDistances(AsMatrix3(F, "F"), AsPoints2d(left, "left_points"), AsPoints2d(right, "right_points"));
        return py::array_t<double>(d.size(), d.data());
      },
      py::arg("F"), py::arg("left_points"), py::arg("right_points"));
  m.def(
      "epilines",
      [](py::handle points, int which_image, py::handle F) {
        Require(which_image == 1 || which_image == 2, "which_image", "1 (points in the left image) or 2 (right)");
        return Rows<3>(EpipolarLines(AsMatrix3(F, "F"), AsPoints2d(points, "points"), which_image));
      },
      py::arg("points"), py::arg("which_image"), py::arg("F"));
  m.def(
      "essential_from_fundamental",
      [](py::handle F, py::handle K1, py::handle K2) {
        return ToNumpy(EssentialFromFundamental(AsMatrix3(F, "F"), AsMatrix3(K1, "K_left"), AsMatrix3(K2, "K_right")));
      },
      py::arg("F"), py::arg("K_left"), py::arg("K_right"));
  m.def(
      "decompose_essential",
      [](py::handle E) {
        const EssentialDecomposition d = DecomposeEssential(AsMatrix3(E, "E"));
        return std::make_tuple(ToNumpy(d.R1), ToNumpy(d.R2), ToNumpy(d.t));
      },
      py::arg("E"));
  m.def(
      "recover_pose",
      [](py::handle E, py::handle left, py::handle right, py::handle K1, py::handle K2, double max_depth) {
        const RelativePose p =
            RecoverPose(AsMatrix3(E, "E"), AsPoints2d(left, "left_points"), AsPoints2d(right, "right_points"),
                        AsMatrix3(K1, "K_left"), AsMatrix3(K2, "K_right"), max_depth);
        return std::make_tuple(ToNumpy(p.right_from_left.R), ToNumpy(p.right_from_left.t), Mask(p.in_front));
      },
      py::arg("E"), py::arg("left_points"), py::arg("right_points"), py::arg("K_left"), py::arg("K_right"),
      py::arg("max_depth") = 50.0);
  m.def(
      "triangulate",
      [](py::handle P1, py::handle P2, py::handle left, py::handle right, const std::string& method) {
        const Matrix34d a = AsProjection(P1, "P1"), b = AsProjection(P2, "P2");
        const Points2d l = AsPoints2d(left, "left_points"), r = AsPoints2d(right, "right_points");
        Require(l.size() == r.size(), "right_points", "as many points as left_points");
        Require(method == "optimal" || method == "dlt", "method", "'optimal' (Lindstrom/Hartley-Sturm) or 'dlt'");
        std::vector<Eigen::Vector3d> X;
        {
          py::gil_scoped_release release;
          X = method == "dlt" ? TriangulateDLT(a, b, l, r) : TriangulateOptimal(a, b, l, r);
        }
        return Rows<3>(X);
      },
      py::arg("P1"), py::arg("P2"), py::arg("left_points"), py::arg("right_points"), py::arg("method") = "optimal");
  m.def("depth_resolution", &DepthResolution, py::arg("depth"), py::arg("focal_px"), py::arg("baseline"),
        py::arg("disparity_step") = 1.0,
        "Depth change of one disparity step at depth Z: Z^2 * step / (f B): stereo is precise only near the rig.");
}

}  // namespace stereorig::py_bindings
