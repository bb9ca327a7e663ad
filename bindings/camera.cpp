// Python bindings of cpp/src/camera: CameraModel, rotations, rigid transforms, undistortion.
#include <pybind11/stl.h>

#include "arrays.h"
#include "modules.h"
#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/ray.h"
#include "stereorig/camera/rigid3.h"
#include "stereorig/camera/rotation.h"
#include "stereorig/camera/undistort.h"

namespace stereorig::py_bindings {
namespace {

CameraModel MakeCamera(py::handle K, py::handle dist, py::handle size, const std::string& model, py::handle R,
                       py::handle P, const std::string& name) {
  const ModelId id = ParseModelName(model);
  const cv::Size sz = AsSize(size, "size");
  std::vector<double> d = dist.is_none() ? std::vector<double>{} : AsVector(dist, "dist");
  CameraModel cam = CameraModel::FromK(id, AsMatrix3(K, "K"), d, sz.width, sz.height);
  if (!R.is_none()) cam.set_rectification(AsMatrix3(R, "R"));
  if (!P.is_none()) cam.set_projection(AsProjection(P, "P"));
  cam.name = name;
  return cam;
}

// The optional (R, new_K, size) of every map-building call, with their defaults: I, the camera's K (a 3x4 P's
// left 3x3 also fits), the camera's size.
struct MapArgs {
  Eigen::Matrix3d R, new_K;
  cv::Size size;
};

MapArgs ParseMapArgs(const CameraModel& c, py::handle R, py::handle new_K, py::handle size) {
  return {R.is_none() ? Eigen::Matrix3d::Identity() : AsMatrix3(R, "R"),
          new_K.is_none() ? c.K() : Eigen::Matrix3d(AsProjection(new_K, "new_K").leftCols<3>()),
          size.is_none() ? cv::Size(c.width(), c.height()) : AsSize(size, "size")};
}

std::string Repr(const CameraModel& c) {
  std::string s = "CameraModel(model='" + std::string(c.model_name()) + "', size=(" + std::to_string(c.width()) + ", " +
                  std::to_string(c.height()) + "), fx=" + std::to_string(c.fx()) + ", fy=" + std::to_string(c.fy()) +
                  ", cx=" + std::to_string(c.cx()) + ", cy=" + std::to_string(c.cy());
  if (!c.dist().empty()) {
    s += ", dist=[";
    const auto d = c.dist();
    for (size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
    s += "]";
  }
  if (!c.name.empty()) s += ", name='" + c.name + "'";
  return s + ")";
}

}  // namespace

void init_camera(py::module_& m) {
  py::class_<CameraModel> cls(m, "CameraModel", R"doc(
A calibrated camera: model, image size and parameters.

Models: ``pinhole`` (no distortion), ``plumb_bob`` (k1 k2 p1 p2 k3, OpenCV/ROS order),
``rational_polynomial`` (k1 k2 p1 p2 k3 k4 k5 k6) and ``equidistant`` (fisheye k1..k4, as
``cv::fisheye``; alias ``fisheye``). Pixel centres are at integer coordinates (OpenCV's convention).
``R`` and ``P`` are ROS camera_info's rectification and projection matrices (identity and [K|0] unless set).
)doc");
  cls.def(py::init([](py::handle K, py::handle dist, py::handle size, const std::string& model, py::handle R,
                      py::handle P, const std::string& name) { return MakeCamera(K, dist, size, model, R, P, name); }),
          py::arg("K"), py::arg("dist") = py::tuple(), py::kw_only(), py::arg("size"), py::arg("model") = "plumb_bob",
          py::arg("R") = py::none(), py::arg("P") = py::none(), py::arg("name") = "",
          "K: 3x3 camera matrix (zero skew). dist: distortion coefficients in OpenCV order (plumb_bob takes 0, 4 "
          "or 5). size: (width, height) in pixels.")
      .def_property_readonly(
          "K", [](const CameraModel& c) { return ToNumpy(c.K()); }, "3x3 camera matrix (a copy).")
      .def_property_readonly(
          "dist",
          [](const CameraModel& c) {
            const auto d = c.dist();
            return ToNumpyVector(Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size())));
          },
          "Distortion coefficients in OpenCV/ROS order (a copy).")
      .def_property_readonly(
          "params",
          [](const CameraModel& c) {
            return ToNumpyVector(Eigen::Map<const Eigen::VectorXd>(c.params().data(), c.num_params()));
          },
          "fx fy cx cy followed by the distortion coefficients (the order of project_jacobians).")
      .def_property_readonly(
          "size", [](const CameraModel& c) { return py::make_tuple(c.width(), c.height()); },
          "(width, height) in pixels.")
      .def_property_readonly("width", &CameraModel::width)
      .def_property_readonly("height", &CameraModel::height)
      .def_property_readonly("model", [](const CameraModel& c) { return std::string(c.model_name()); })
      .def_property_readonly(
          "R", [](const CameraModel& c) { return ToNumpy(c.rectification()); },
          "ROS rectification matrix (identity unless set).")
      .def_property_readonly(
          "P", [](const CameraModel& c) { return ToNumpy(c.projection()); },
          "ROS 3x4 projection matrix ([K | 0] unless set).")
      .def_readwrite("name", &CameraModel::name)
      .def(
          "project",
          [](const CameraModel& c, py::handle points) {
            return MapPoints(points, "points", 3, 2,
                             [&](const double* in, std::size_t n, double* out) { c.ProjectMany(in, n, out); });
          },
          py::arg("points"),
          "Pixels (N, 2) of camera-frame points (N, 3). Points with z <= 0 or a NaN or infinite coordinate give NaN. "
          "Input is copied to float64 "
          "when it is not C-contiguous float64 already.")
      .def(
          "project_jacobians",
          [](const CameraModel& c, py::handle points) {
            DoubleArray p = AsPoints(points, "points", 3);
            const py::ssize_t n = p.ndim() == 1 ? 1 : p.shape(0);
            const int np = c.num_params();
            DoubleArray uv({n, py::ssize_t(2)});
            DoubleArray jp({n, py::ssize_t(2), py::ssize_t(3)});
            DoubleArray jk({n, py::ssize_t(2), py::ssize_t(np)});
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                Eigen::Vector2d x;
                Eigen::Matrix<double, 2, 3> dp;
                Eigen::MatrixXd dk;
                double* u = uv.mutable_data() + 2 * i;
                double* a = jp.mutable_data() + 6 * i;
                double* b = jk.mutable_data() + 2 * np * i;
                if (c.ProjectJacobians(Eigen::Vector3d(p.data() + 3 * i), &x, &dp, &dk)) {
                  u[0] = x[0];
                  u[1] = x[1];
                  for (int r = 0; r < 2; ++r) {
                    for (int k = 0; k < 3; ++k) a[3 * r + k] = dp(r, k);
                    for (int k = 0; k < np; ++k) b[np * r + k] = dk(r, k);
                  }
                } else {
                  std::fill(u, u + 2, NAN);
                  std::fill(a, a + 6, NAN);
                  std::fill(b, b + 2 * np, NAN);
                }
              }
            }
            return py::make_tuple(uv, jp, jk);
          },
          py::arg("points"),
          "(pixels (N, 2), d_pixels/d_point (N, 2, 3), d_pixels/d_params (N, 2, len(params))) by automatic "
          "differentiation of the model. NaN for points with z <= 0.")
      .def(
          "unproject",
          [](const CameraModel& c, py::handle pixels) {
            return MapPoints(pixels, "pixels", 2, 3,
                             [&](const double* in, std::size_t n, double* out) { c.UnprojectMany(in, n, out); });
          },
          py::arg("pixels"),
          "Rays (N, 3) with z = 1 of pixels (N, 2): the distortion is inverted by Newton's method with a "
          "convergence test. Pixels where it does not converge (or converges past a fold of the distortion) "
          "give NaN rows rather than a wrong ray.")
      .def(
          "undistort_points",
          [](const CameraModel& c, py::handle pixels, py::handle R, py::handle P) {
            const Eigen::Matrix3d Rm = R.is_none() ? Eigen::Matrix3d::Identity() : AsMatrix3(R, "R");
            std::optional<Matrix34d> Pm;
            if (!P.is_none()) Pm = AsProjection(P, "P");
            return MapPoints(pixels, "pixels", 2, 2, [&](const double* in, std::size_t n, double* out) {
              c.UndistortPoints(in, n, Rm, Pm ? &*Pm : nullptr, out);
            });
          },
          py::arg("pixels"), py::arg("R") = py::none(), py::arg("P") = py::none(),
          "Like cv2.undistortPoints: pixels (N, 2) to normalized coordinates, or with R (3x3) and P (3x3 or 3x4, "
          "left 3x3 used) to rectified pixels. NaN where the distortion does not invert.")
      .def(
          "undistort_rectify_map",
          [](const CameraModel& c, py::handle R, py::handle new_K, py::handle size) {
            const MapArgs a = ParseMapArgs(c, R, new_K, size);
            cv::Mat mx, my;
            {
              py::gil_scoped_release release;
              UndistortRectifyMap(c, a.R, a.new_K, a.size, &mx, &my);
            }
            return py::make_tuple(ToArray(mx), ToArray(my));
          },
          py::arg("R") = py::none(), py::arg("new_K") = py::none(), py::arg("size") = py::none(),
          "(map_x, map_y) float32 maps like cv2.initUndistortRectifyMap(K, dist, R, new_K, size, CV_32FC1). "
          "new_K may be a 3x4 P (left 3x3 used). Defaults: R = I, new_K = K, size = the camera's.")
      .def(
          "undistort",
          [](const CameraModel& c, py::handle image, py::handle new_K) {
            py::object keep;
            cv::Mat img = AsImage(image, "image", &keep);
            std::optional<Eigen::Matrix3d> Km;
            if (!new_K.is_none()) Km = AsMatrix3(new_K, "new_K");
            cv::Mat out;
            {
              py::gil_scoped_release release;
              out = Undistort(c, img, Km ? &*Km : nullptr);
            }
            return ToArray(out);
          },
          py::arg("image"), py::arg("new_K") = py::none(),
          "Undistorted image (bilinear, black outside), same dtype and channels. image: (H, W) or (H, W, C) "
          "uint8/uint16/float32, read without copying when rows are contiguous.")
      .def(
          "optimal_new_K",
          [](const CameraModel& c, double alpha, py::handle new_size) {
            const cv::Size sz = new_size.is_none() ? cv::Size() : AsSize(new_size, "new_size");
            cv::Rect roi;
            Eigen::Matrix3d K = OptimalNewK(c, alpha, sz, &roi);
            return py::make_tuple(ToNumpy(K), py::make_tuple(roi.x, roi.y, roi.width, roi.height));
          },
          py::arg("alpha"), py::arg("new_size") = py::none(),
          "(new_K, (x, y, w, h) valid ROI) like cv2.getOptimalNewCameraMatrix: alpha = 0 keeps only valid "
          "pixels, 1 keeps all source pixels.")
      .def("__repr__", &Repr)
      .def(
          "__eq__",
          [](const CameraModel& a, py::object other) -> py::object {
            if (!py::isinstance<CameraModel>(other)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
            return py::bool_(a == other.cast<const CameraModel&>());
          },
          py::arg("other"))
      .def(
          "__ne__",
          [](const CameraModel& a, py::object other) -> py::object {
            if (!py::isinstance<CameraModel>(other)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
            return py::bool_(a != other.cast<const CameraModel&>());
          },
          py::arg("other"))
      .def(py::pickle(
          [](const CameraModel& c) {
            return py::make_tuple(
                std::string(c.model_name()), c.width(), c.height(), c.params(), ToNumpy(c.rectification()),
                c.has_projection() ? py::object(ToNumpy(c.projection())) : py::object(py::none()), c.name);
          },
          [](py::tuple t) {
            if (t.size() != 7) throw py::value_error("CameraModel: bad pickle state");
            CameraModel c(ParseModelName(t[0].cast<std::string>()), t[1].cast<int>(), t[2].cast<int>(),
                          t[3].cast<std::vector<double>>());
            c.set_rectification(AsMatrix3(t[4], "R"));
            if (!t[5].is_none()) c.set_projection(AsProjection(t[5], "P"));
            c.name = t[6].cast<std::string>();
            return c;
          }));
  cls.attr("__hash__") = py::none();

  py::class_<Undistorter>(m, "Undistorter", R"doc(
Undistortion (and rectification) maps built once and applied to every frame: keep one per camera in a
pipeline instead of calling ``CameraModel.undistort`` per frame (which rebuilds the maps each time).

``Undistorter(camera, new_K=None, R=None, size=None)``: new_K defaults to K (a 3x4 P's left 3x3 fits), R to
identity, size to the camera's. Calling it on an image returns the undistorted image (bilinear, black
outside), same dtype and channels, with the GIL released.
)doc")
      .def(py::init([](const CameraModel& c, py::handle new_K, py::handle R, py::handle size) {
             const MapArgs a = ParseMapArgs(c, R, new_K, size);
             py::gil_scoped_release release;
             return std::make_unique<Undistorter>(c, a.R, a.new_K, a.size);
           }),
           py::arg("camera"), py::arg("new_K") = py::none(), py::arg("R") = py::none(), py::arg("size") = py::none())
      .def(
          "__call__",
          [](const Undistorter& u, py::handle image) {
            py::object keep;
            cv::Mat img = AsImage(image, "image", &keep);
            cv::Mat out;
            {
              py::gil_scoped_release release;
              out = u(img);
            }
            return ToArray(out);
          },
          py::arg("image"))
      .def_property_readonly(
          "map_x", [](const Undistorter& u) { return ToArray(u.map_x()); },
          "float32 x map, as cv2.initUndistortRectifyMap's (shares memory, read-only use).")
      .def_property_readonly("map_y", [](const Undistorter& u) { return ToArray(u.map_y()); })
      .def_property_readonly("new_K", [](const Undistorter& u) { return ToNumpy(u.new_K()); })
      .def_property_readonly(
          "size", [](const Undistorter& u) { return py::make_tuple(u.new_size().width, u.new_size().height); })
      .def_property_readonly("camera", [](const Undistorter& u) { return u.camera(); });

  // ---- rotations ----------------------------------------------------------------------------------
  m.def(
      "rodrigues_to_matrix", [](py::handle rvec) { return ToNumpy(RodriguesToMatrix(AsVector3(rvec, "rvec"))); },
      py::arg("rvec"), "3x3 rotation matrix of an angle-axis vector (angle = norm, radians).");
  m.def(
      "matrix_to_rodrigues", [](py::handle R) { return ToNumpyVector(MatrixToRodrigues(AsMatrix3(R, "R"))); },
      py::arg("R"), "Angle-axis vector (3,) of a rotation matrix, angle in [0, pi]; exact near 0 and pi.");
  m.def("rotation_x", [](double a) { return ToNumpy(RotationX(a)); }, py::arg("angle"));
  m.def("rotation_y", [](double a) { return ToNumpy(RotationY(a)); }, py::arg("angle"));
  m.def("rotation_z", [](double a) { return ToNumpy(RotationZ(a)); }, py::arg("angle"));
  m.def(
      "euler_to_matrix", [](double psi, double phi, double theta) { return ToNumpy(EulerToMatrix(psi, phi, theta)); },
      py::arg("psi"), py::arg("phi"), py::arg("theta"), "R = Rx(psi) Ry(phi) Rz(theta) (the lecture's convention).");
  m.def(
      "matrix_to_euler",
      [](py::handle R) {
        const Eigen::Vector3d e = MatrixToEuler(AsMatrix3(R, "R"));
        return py::make_tuple(e[0], e[1], e[2]);
      },
      py::arg("R"), "(psi, phi, theta) with R = Rx(psi) Ry(phi) Rz(theta); theta = 0 at gimbal lock.");

  // ---- rigid transforms ---------------------------------------------------------------------------
  py::class_<Rigid3d>(m, "Rigid3", R"doc(
Rigid transform b_from_a: p_b = R p_a + t. Name variables by the frames (``cam_from_world``) and compose
as the names read: ``c_from_a = c_from_b @ b_from_a``.
)doc")
      .def(py::init([](py::handle R, py::handle t) {
             Eigen::Matrix3d Rm = R.is_none() ? Eigen::Matrix3d::Identity() : AsMatrix3(R, "R");
             if (!R.is_none()) RequireRotation(Rm, "R");
             Eigen::Vector3d tv = t.is_none() ? Eigen::Vector3d::Zero() : AsVector3(t, "t");
             return Rigid3d(Rm, tv);
           }),
           py::arg("R") = py::none(), py::arg("t") = py::none())
      .def_static(
          "from_rvec",
          [](py::handle rvec, py::handle t) {
            const Eigen::Vector3d w = AsVector3(rvec, "rvec");
            const Eigen::Vector3d tv = AsVector3(t, "t");
            return Rigid3d(RodriguesToMatrix(w), tv);
          },
          py::arg("rvec"), py::arg("t"), "From OpenCV's (rvec, tvec).")
      .def_property_readonly("R", [](const Rigid3d& T) { return ToNumpy(T.R); })
      .def_property_readonly("t", [](const Rigid3d& T) { return ToNumpyVector(T.t); })
      .def_property_readonly("rvec", [](const Rigid3d& T) { return ToNumpyVector(MatrixToRodrigues(T.R)); })
      .def_property_readonly(
          "matrix", [](const Rigid3d& T) { return ToNumpy(T.Matrix()); }, "4x4 homogeneous matrix.")
      .def("inverse", &Rigid3d::Inverse, "a_from_b of this b_from_a.")
      .def("__matmul__", [](const Rigid3d& a, const Rigid3d& b) { return a * b; })
      .def(
          "apply",
          [](const Rigid3d& T, py::handle points) {
            return MapPoints(points, "points", 3, 3, [&](const double* in, std::size_t n, double* out) {
              for (std::size_t i = 0; i < n; ++i)
                Eigen::Map<Eigen::Vector3d>(out + 3 * i) = T * Eigen::Vector3d(in + 3 * i);
            });
          },
          py::arg("points"), "Points (N, 3) of frame a mapped to frame b.")
      .def("__repr__", [](const Rigid3d& T) {
        const Eigen::Vector3d w = MatrixToRodrigues(T.R);
        return "Rigid3(rvec=[" + std::to_string(w.x()) + ", " + std::to_string(w.y()) + ", " + std::to_string(w.z()) +
               "], t=[" + std::to_string(T.t.x()) + ", " + std::to_string(T.t.y()) + ", " + std::to_string(T.t.z()) +
               "])";
      });

  m.def(
      "pixel_ray",
      [](const CameraModel& cam, const Rigid3d& cam_from_world, py::handle pixel) {
        DoubleArray p = AsPoints(pixel, "pixel", 2);
        if (p.ndim() != 1) throw py::value_error("pixel: expected one (u, v)");
        const Ray ray = PixelRay(cam, cam_from_world, Eigen::Vector2d(p.data()));
        return py::make_tuple(ToNumpyVector(ray.origin), ToNumpyVector(ray.direction));
      },
      py::arg("camera"), py::arg("cam_from_world"), py::arg("pixel"),
      "(origin, unit direction) in the world frame: every point origin + s * direction, s > 0, images to pixel.");
}

}  // namespace stereorig::py_bindings
