// Bindings of the depth layer's processing part: depth to points (ray tables, normals), PLY/PCD writers,
// depth <-> colour registration, the depth error model.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>

#include "arrays.h"
#include "modules.h"
#include "stereorig/depth/error_model.h"
#include "stereorig/depth/point_cloud.h"
#include "stereorig/depth/point_cloud_io.h"
#include "stereorig/depth/registration.h"

namespace stereorig::py_bindings {
namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using ByteArray = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

py::array Ensure(py::handle obj, const char* name, const char* expected) {
  if (obj.is_none()) throw py::type_error(std::string(name) + ": expected " + expected + ", got None");
  py::array a;
  try {
    a = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::type_error(std::string(name) + ": expected " + expected);
  return a;
}

// A depth image: (H, W) or (H, W, 1) uint16 (units of depth_scale metres, 0 = none) or float32 metres. Read in
// place when its rows are contiguous, else copied into *keep.
DepthView AsDepth(py::handle obj, double depth_scale, py::object* keep) {
  const cv::Mat m = AsImage(obj, "depth", keep, {kImageU16 | kImageF32, kOneChannel});
  DepthView v;
  v.data = m.data;
  v.width = m.cols;
  v.height = m.rows;
  v.stride = m.step[0];
  v.encoding = m.depth() == CV_16U ? DepthEncoding::kUint16 : DepthEncoding::kFloat32;
  v.metres_per_unit = depth_scale;
  RequireValidDepth(v, "depth");
  return v;
}

// An 8-bit (H, W) or (H, W, C) image, C in 1, 3, 4.
ColorView AsColor(py::handle obj, const char* name, py::object* keep) {
  const cv::Mat m = AsImage(obj, name, keep, {kImageU8, ImageSpec{}.channels});
  return {m.data, m.cols, m.rows, m.channels(), m.step[0]};
}

// Points (N, 3) or (H, W, 3) of any real dtype as C-contiguous float32 (a copy unless they already are).
FloatArray AsCloudPoints(py::handle obj, std::size_t* width, std::size_t* height) {
  py::array a = Ensure(obj, "points", "an (N, 3) or (H, W, 3) array");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error("points: expected a real numeric dtype, got " + std::string(py::str(a.dtype())));
  }
  if (!((a.ndim() == 2 || a.ndim() == 3) && a.shape(a.ndim() - 1) == 3)) {
    throw py::value_error("points: expected shape (N, 3) or (H, W, 3), got " + ShapeOf(a));
  }
  *height = a.ndim() == 3 ? static_cast<std::size_t>(a.shape(0)) : 1;
  *width = static_cast<std::size_t>(a.ndim() == 3 ? a.shape(1) : a.shape(0));
  return FloatArray::ensure(a);
}

// Optional per-point data with the points' leading shape and 3 channels.
py::array AsPerPoint(py::handle obj, const char* name, const py::array& points, bool bytes) {
  if (obj.is_none()) return py::array();
  py::array a = Ensure(obj, name, "an array");
  if (bytes && !a.dtype().is(py::dtype::of<std::uint8_t>())) {
    throw py::type_error(std::string(name) + ": expected dtype uint8, got " + std::string(py::str(a.dtype())));
  }
  bool same = a.ndim() == points.ndim();
  for (py::ssize_t i = 0; same && i < a.ndim(); ++i) same = a.shape(i) == points.shape(i);
  if (!same)
    throw py::value_error(std::string(name) + ": expected shape " + ShapeOf(points) + " to match points, got " +
                          ShapeOf(a));
  if (bytes) return ByteArray::ensure(a);
  return FloatArray::ensure(a);
}

CloudEncoding Encoding(bool binary) { return binary ? CloudEncoding::kBinary : CloudEncoding::kAscii; }

PointCloudView CloudView(py::handle points, py::handle colors, py::handle normals, FloatArray* p, py::array* c,
                         py::array* n) {
  PointCloudView v;
  *p = AsCloudPoints(points, &v.width, &v.height);
  *c = AsPerPoint(colors, "colors", *p, true);
  *n = AsPerPoint(normals, "normals", *p, false);
  v.xyz = p->data();
  if (!colors.is_none()) v.rgb = static_cast<const std::uint8_t*>(c->data());
  if (!normals.is_none()) v.normals = static_cast<const float*>(n->data());
  return v;
}

// f(z) over a float or an array of any shape (float64 out, NaN in -> NaN out).
template <typename F>
py::object Elementwise(py::handle z, F&& f) {
  if (py::isinstance<py::float_>(z) || py::isinstance<py::int_>(z)) return py::float_(f(py::cast<double>(z)));
  py::array a = Ensure(z, "z", "a depth or an array of depths");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') throw py::type_error("z: expected real numbers");
  auto in = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  py::array_t<double> out(std::vector<py::ssize_t>(in.shape(), in.shape() + in.ndim()));
  const double* src = in.data();
  double* dst = out.mutable_data();
  for (py::ssize_t i = 0; i < in.size(); ++i) dst[i] = std::isnan(src[i]) ? NAN : f(src[i]);
  return std::move(out);
}

}  // namespace

void init_depth(py::module_& m) {
  // ---- point clouds ---------------------------------------------------------------------------------
  py::class_<DepthRayTable>(m, "DepthRayTable", R"doc(
The ray (x, y, 1) of every pixel centre of a camera, unprojected once through its model (distortion exact):
depth frames then become points with one multiply per coordinate. Pixels where the model does not invert
have NaN rays (and so NaN points).
)doc")
      .def(py::init([](const CameraModel& camera) {
             py::gil_scoped_release release;
             return new DepthRayTable(camera);
           }),
           py::arg("camera"))
      .def_property_readonly("camera", &DepthRayTable::camera)
      .def_property_readonly("size", [](const DepthRayTable& t) { return py::make_tuple(t.width(), t.height()); })
      .def_property_readonly("num_invalid", &DepthRayTable::num_invalid)
      .def_property_readonly(
          "rays",
          [](const DepthRayTable& t) {
            FloatArray out({py::ssize_t(t.height()), py::ssize_t(t.width()), py::ssize_t(2)});
            float* o = out.mutable_data();
            for (std::size_t i = 0; i < static_cast<std::size_t>(t.width()) * t.height(); ++i) {
              o[2 * i] = t.x()[i];
              o[2 * i + 1] = t.y()[i];
            }
            return out;
          },
          "(H, W, 2) float32 (x, y) of each pixel's ray with z = 1 (a copy).");

  m.def(
      "depth_to_points",
      [](const DepthRayTable& rays, py::handle depth, double depth_scale, double min_depth, double max_depth,
         py::handle color, bool organized, bool normals, double max_jump) {
        py::object keep_d, keep_c;
        const DepthView dv = AsDepth(depth, depth_scale, &keep_d);
        if (dv.width != rays.width() || dv.height != rays.height()) {
          throw py::value_error("depth: expected the camera's size " + std::to_string(rays.width()) + "x" +
                                std::to_string(rays.height()) + " (width x height), got " + std::to_string(dv.width) +
                                "x" + std::to_string(dv.height));
        }
        ColorView cv;
        if (!color.is_none()) {
          cv = AsColor(color, "color", &keep_c);
          if (cv.width != dv.width || cv.height != dv.height) {
            throw py::value_error("color: expected the depth image's size (a registered colour image), got " +
                                  std::to_string(cv.width) + "x" + std::to_string(cv.height));
          }
        }
        const py::ssize_t h = dv.height, w = dv.width;
        const std::size_t n = static_cast<std::size_t>(w) * h;
        FloatArray grid({h, w, py::ssize_t(3)});
        FloatArray nrm;
        if (normals) nrm = FloatArray({h, w, py::ssize_t(3)});
        ByteArray rgb;
        if (cv.data) rgb = ByteArray({h, w, py::ssize_t(3)});
        float* g = grid.mutable_data();
        float* nn = normals ? nrm.mutable_data() : nullptr;
        std::uint8_t* c = cv.data ? rgb.mutable_data() : nullptr;
        std::vector<float> xyz;
        std::vector<std::uint32_t> index;
        {
          py::gil_scoped_release release;
          DepthToOrganizedPoints(rays, dv, g, DepthRange{min_depth, max_depth});
          if (nn) OrganizedNormals(g, dv.width, dv.height, nn, max_jump);
          if (c) {
            for (py::ssize_t y = 0; y < h; ++y) {
              const std::uint8_t* row = cv.data + y * cv.stride;
              for (py::ssize_t x = 0; x < w; ++x) {
                std::uint8_t* o = c + 3 * (y * w + x);
                const std::uint8_t* p = row + x * cv.channels;
                o[0] = p[0];
                o[1] = p[cv.channels >= 3 ? 1 : 0];
                o[2] = p[cv.channels >= 3 ? 2 : 0];
              }
            }
          }
          if (!organized) CompactPoints(g, n, &xyz, &index);
        }
        if (organized) {
          return py::make_tuple(py::object(grid), c ? py::object(rgb) : py::none(), nn ? py::object(nrm) : py::none(),
                                py::object(py::none()));
        }
        const py::ssize_t k = static_cast<py::ssize_t>(index.size());
        FloatArray pts({k, py::ssize_t(3)});
        py::array_t<std::int64_t> idx(k);
        std::memcpy(pts.mutable_data(), xyz.data(), xyz.size() * sizeof(float));
        FloatArray nout;
        ByteArray cout;
        if (nn) nout = FloatArray({k, py::ssize_t(3)});
        if (c) cout = ByteArray({k, py::ssize_t(3)});
        for (py::ssize_t i = 0; i < k; ++i) {
          idx.mutable_data()[i] = index[i];
          if (nn) std::memcpy(nout.mutable_data() + 3 * i, nn + 3 * std::size_t(index[i]), 3 * sizeof(float));
          if (c) std::memcpy(cout.mutable_data() + 3 * i, c + 3 * std::size_t(index[i]), 3);
        }
        return py::make_tuple(py::object(pts), c ? py::object(cout) : py::none(), nn ? py::object(nout) : py::none(),
                              py::object(idx));
      },
      py::arg("rays"), py::arg("depth"), py::arg("depth_scale") = 0.001, py::arg("min_depth") = 0.0,
      py::arg("max_depth") = INFINITY, py::arg("color") = py::none(), py::arg("organized") = false,
      py::arg("normals") = false, py::arg("max_relative_jump") = 0.05,
      "(points, colors or None, normals or None, pixel indices or None). See stereorig.depth_to_points.");

  m.def(
      "organized_normals",
      [](py::handle points, double max_jump) {
        std::size_t w, h;
        FloatArray p = AsCloudPoints(points, &w, &h);
        if (p.ndim() != 3) throw py::value_error("points: expected an organized (H, W, 3) cloud, got " + ShapeOf(p));
        FloatArray out({py::ssize_t(h), py::ssize_t(w), py::ssize_t(3)});
        {
          py::gil_scoped_release release;
          OrganizedNormals(p.data(), static_cast<int>(w), static_cast<int>(h), out.mutable_data(), max_jump);
        }
        return out;
      },
      py::arg("points"), py::arg("max_relative_jump") = 0.05,
      "Unit normals (H, W, 3) float32 of an organized cloud from its 4-neighbours, towards the camera; NaN where "
      "there is no tangent (no neighbour, or only across a depth jump > max_relative_jump * Z).");

  // ---- files ----------------------------------------------------------------------------------------
  m.def(
      "write_ply",
      [](const std::string& path, py::handle points, py::handle colors, py::handle normals, bool binary) {
        FloatArray p;
        py::array c, n;
        const PointCloudView v = CloudView(points, colors, normals, &p, &c, &n);
        py::gil_scoped_release release;
        return WritePly(path, v, Encoding(binary));
      },
      py::arg("path"), py::arg("points"), py::arg("colors") = py::none(), py::arg("normals") = py::none(),
      py::arg("binary") = true,
      "PLY (binary little-endian, or ASCII) of points (N, 3) / (H, W, 3), optional uint8 RGB colors and normals of "
      "the same shape; non-finite points are skipped. Returns the number written. Inputs are copied to float32 "
      "when they are not C-contiguous float32.");
  m.def(
      "write_pcd",
      [](const std::string& path, py::handle points, py::handle colors, py::handle normals, bool binary,
         bool organized) {
        FloatArray p;
        py::array c, n;
        const PointCloudView v = CloudView(points, colors, normals, &p, &c, &n);
        py::gil_scoped_release release;
        return WritePcd(path, v, Encoding(binary), organized);
      },
      py::arg("path"), py::arg("points"), py::arg("colors") = py::none(), py::arg("normals") = py::none(),
      py::arg("binary") = true, py::arg("organized") = true,
      "PCD v0.7 (binary or ASCII). An (H, W, 3) cloud with organized=True keeps its grid and NaN points (PCL's "
      "organized cloud); otherwise only the finite points are written (HEIGHT 1). rgb is packed 0x00RRGGBB (U 4).");

  // ---- registration ---------------------------------------------------------------------------------
  py::class_<DepthColorRegistration>(m, "DepthColorRegistration", R"doc(
Software registration of a depth camera with a colour camera from their models and the pose color_from_depth
(p_color = R p_depth + t). Tables are built once; each call is one pass over the depth image.
depth_to_color: depth resampled into the colour camera, z-buffered (foreground wins), no interpolation across
depth edges, holes stay NaN. color_to_depth: the colour of each depth pixel where the colour camera sees that
surface (bilinear at 1/16 pixel over the colour pixels showing it), else none.
)doc")
      .def(py::init([](const CameraModel& d, const CameraModel& c, const Rigid3d& pose, double tol, double margin) {
             RegistrationOptions o;
             o.occlusion_tolerance = tol;
             o.splat_margin = margin;
             py::gil_scoped_release release;
             return new DepthColorRegistration(d, c, pose, o);
           }),
           py::arg("depth_camera"), py::arg("color_camera"), py::arg("color_from_depth"), py::kw_only(),
           py::arg("occlusion_tolerance") = 0.02, py::arg("splat_margin") = 0.05)
      .def_property_readonly("depth_camera", &DepthColorRegistration::depth_camera)
      .def_property_readonly("color_camera", &DepthColorRegistration::color_camera)
      .def_property_readonly("color_from_depth", &DepthColorRegistration::color_from_depth)
      .def_property_readonly("occlusion_tolerance",
                             [](const DepthColorRegistration& r) { return r.options().occlusion_tolerance; })
      .def_property_readonly("splat_margin", [](const DepthColorRegistration& r) { return r.options().splat_margin; })
      .def(
          "depth_to_color",
          [](const DepthColorRegistration& r, py::handle depth, double depth_scale) {
            py::object keep;
            const DepthView dv = AsDepth(depth, depth_scale, &keep);
            FloatArray out({py::ssize_t(r.color_camera().height()), py::ssize_t(r.color_camera().width())});
            float* o = out.mutable_data();
            py::gil_scoped_release release;
            r.DepthToColor(dv, o);
            return out;
          },
          py::arg("depth"), py::arg("depth_scale") = 0.001,
          "Depth (H_color, W_color) float32 metres in the colour camera (Z along its axis), NaN = no value. depth: "
          "(H, W) uint16 (depth_scale metres per unit) or float32 metres, the depth camera's size.")
      .def(
          "color_to_depth",
          [](const DepthColorRegistration& r, py::handle depth, py::handle color, double depth_scale) {
            py::object keep_d, keep_c;
            const DepthView dv = AsDepth(depth, depth_scale, &keep_d);
            const ColorView cv = AsColor(color, "color", &keep_c);
            const py::ssize_t h = dv.height, w = dv.width;
            py::array_t<std::uint8_t> out =
                cv.channels == 1 ? ByteArray({h, w}) : ByteArray({h, w, py::ssize_t(cv.channels)});
            py::array_t<bool> valid({h, w});
            std::uint8_t* o = out.mutable_data();
            auto* vmask = reinterpret_cast<std::uint8_t*>(valid.mutable_data());
            {
              py::gil_scoped_release release;
              r.ColorToDepth(dv, cv, o, vmask);
            }
            return py::make_tuple(out, valid);
          },
          py::arg("depth"), py::arg("color"), py::arg("depth_scale") = 0.001,
          "(colour of each depth pixel (H, W[, C]) uint8, 0 where none; valid (H, W) bool). color: the colour camera's "
          "size, uint8 with 1, 3 or 4 channels.");

  // ---- error model ----------------------------------------------------------------------------------
  m.def(
      "depth_uncertainty",
      [](py::handle z, double f, double b, double sigma_d, double m) {
        return Elementwise(z, [&](double v) { return DepthUncertainty(v, f, b, sigma_d, m); });
      },
      py::arg("z"), py::arg("focal_px"), py::arg("baseline"), py::arg("sigma_d"), py::arg("disparity_scale") = 1.0,
      "sigma_Z = Z^2 m sigma_d / (f b) (m: disparity_scale, Khoshelham & Oude Elberink 2012's d = m d' + n; 1 when "
      "sigma_d is in pixels). z: metres, a float or an array (NaN stays NaN).");
  m.def(
      "depth_quantization_step",
      [](py::handle z, double f, double b, double step) {
        return Elementwise(z, [&](double v) { return DepthQuantizationStep(v, f, b, step); });
      },
      py::arg("z"), py::arg("focal_px"), py::arg("baseline"), py::arg("disparity_step") = 0.125,
      "Spacing of the depth levels Z^2 q / (f b) of a sensor whose disparities are multiples of q px (Kinect: 1/8).");

  py::class_<DepthErrorModel>(m, "DepthErrorModel", R"doc(
Error model of a triangulating depth sensor: focal length f (px), baseline b (m), disparity noise sigma_d (px)
and disparity quantization step (px, 0 = none). Defaults: Kinect v1 (f 580 px, b 7.5 cm, 1/8 px steps,
sigma_d 0.07 px, i.e. about 4 cm at 5 m, the maximum random error Khoshelham & Oude Elberink 2012 report).
)doc")
      .def(py::init([](double f, double b, double s, double q) {
             DepthErrorModel e{f, b, s, q};
             e.Validate();
             return e;
           }),
           py::arg("focal_px") = 580.0, py::arg("baseline") = 0.075, py::arg("sigma_d") = 0.07,
           py::arg("disparity_step") = 0.125)
      .def_readonly("focal_px", &DepthErrorModel::focal_px)
      .def_readonly("baseline", &DepthErrorModel::baseline)
      .def_readonly("sigma_d", &DepthErrorModel::sigma_disparity)
      .def_readonly("disparity_step", &DepthErrorModel::disparity_step)
      .def(
          "sigma",
          [](const DepthErrorModel& e, py::handle z) { return Elementwise(z, [&](double v) { return e.Sigma(v); }); },
          py::arg("z"), "sigma_Z (m) at depth z (m): float or array.")
      .def(
          "quantization_step",
          [](const DepthErrorModel& e, py::handle z) {
            return Elementwise(z, [&](double v) { return e.QuantizationStep(v); });
          },
          py::arg("z"), "Depth level spacing (m) at z; 0 without quantization.")
      .def(
          "total_sigma",
          [](const DepthErrorModel& e, py::handle z) {
            return Elementwise(z, [&](double v) { return e.TotalSigma(v); });
          },
          py::arg("z"), "sqrt(sigma^2 + step^2 / 12): noise plus uniform quantization noise (sigma_d >~ step / 2).")
      .def(
          "uncertainty_map",
          [](const DepthErrorModel& e, py::handle depth, double depth_scale) {
            py::object keep;
            const DepthView dv = AsDepth(depth, depth_scale, &keep);
            FloatArray sigma({py::ssize_t(dv.height), py::ssize_t(dv.width)}),
                step({py::ssize_t(dv.height), py::ssize_t(dv.width)});
            float* s = sigma.mutable_data();
            float* q = step.mutable_data();
            {
              py::gil_scoped_release release;
              DepthUncertaintyMap(dv, e, s, q);
            }
            return py::make_tuple(sigma, step);
          },
          py::arg("depth"), py::arg("depth_scale") = 0.001,
          "(sigma_Z, quantization step) per pixel, (H, W) float32 metres, NaN where the depth has no value.")
      .def("__repr__", [](const DepthErrorModel& e) {
        return "DepthErrorModel(focal_px=" + std::to_string(e.focal_px) + ", baseline=" + std::to_string(e.baseline) +
               ", sigma_d=" + std::to_string(e.sigma_disparity) +
               ", disparity_step=" + std::to_string(e.disparity_step) + ")";
      });
}

}  // namespace stereorig::py_bindings
