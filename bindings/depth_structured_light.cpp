// Python bindings of the structured-light part of the depth layer: Scene (planes and boxes) and its ray
// caster, SpeckleProjector and the IR simulator, the reference image, SpeckleDecoder / decode_speckle, and
// the Kinect raw 11-bit conversion.
#include <pybind11/stl.h>

#include <limits>

#include "arrays.h"
#include "modules.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/scene.h"
#include "stereorig/depth/speckle_simulator.h"
#include "stereorig/depth/structured_light.h"

namespace stereorig::py_bindings {
namespace {

CameraModel KinectIrCamera() { return CameraModel(ModelId::kPinhole, 640, 480, {580.0, 580.0, 319.5, 239.5}); }

Rigid3d PoseOrIdentity(py::handle pose, const char* name) {
  if (pose.is_none()) return Rigid3d();
  try {
    return pose.cast<Rigid3d>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(name) + ": expected a stereorig.Rigid3 or None");
  }
}

constexpr ImageSpec kIrImage{kImageU8 | kImageU16, kOneChannel};

SpeckleRenderOptions RenderOptions(int supersampling, double pattern_level, double ambient, double blur_sigma,
                                   bool falloff, double falloff_distance, double electrons_per_dn, double read_noise,
                                   std::uint64_t noise_seed, int num_threads) {
  SpeckleRenderOptions o;
  o.supersampling = supersampling;
  o.pattern_level = pattern_level;
  o.ambient = ambient;
  o.blur_sigma = blur_sigma;
  o.falloff = falloff;
  o.falloff_distance = falloff_distance;
  o.electrons_per_dn = electrons_per_dn;
  o.read_noise = read_noise;
  o.noise_seed = noise_seed;
  o.num_threads = num_threads;
  return o;
}

SpeckleDecodeOptions DecodeOptions(const std::string& method, double z_min, double z_max, int block_size,
                                   py::handle census, int paths, int p1, int p2, double uniqueness, double lr_check,
                                   bool subpixel, int speckle_size, double speckle_range, int normalize_window,
                                   double normalize_eps, int num_threads) {
  SpeckleDecodeOptions o;
  o.normalize_window = normalize_window;
  o.normalize_eps = normalize_eps;
  if (method == "block") {
    o.method = SpeckleMatcher::kBlock;
  } else if (method == "sgm") {
    o.method = SpeckleMatcher::kSGM;
  } else {
    throw InvalidArgument("method: expected \"block\" or \"sgm\", got \"" + method + "\"");
  }
  o.z_min = z_min;
  o.z_max = z_max;
  for (StereoMatchOptions* m : {static_cast<StereoMatchOptions*>(&o.block), static_cast<StereoMatchOptions*>(&o.sgm)}) {
    m->uniqueness = uniqueness;
    m->lr_check = lr_check;
    m->subpixel = subpixel;
    m->speckle_size = speckle_size;
    m->speckle_range = speckle_range;
    m->num_threads = num_threads;
  }
  o.block.block_size = block_size;
  std::pair<int, int> c;
  try {
    c = census.cast<std::pair<int, int>>();
  } catch (const py::cast_error&) {
    throw py::value_error("census: expected a (width, height) pair of odd ints, e.g. (9, 7)");
  }
  o.sgm.census_width = c.first;
  o.sgm.census_height = c.second;
  o.sgm.paths = paths;
  o.sgm.p1 = p1;
  o.sgm.p2 = p2;
  return o;
}

py::object DecodeWith(const SpeckleDecoder& decoder, py::handle ir, py::handle reference, bool return_disparity) {
  py::object keep_i, keep_r;
  const cv::Mat i = AsImage(ir, "ir", &keep_i, kIrImage);
  const cv::Mat r = AsImage(reference, "reference", &keep_r, kIrImage);
  cv::Mat depth, disparity;
  {
    py::gil_scoped_release release;
    depth = decoder.Decode(i, r, return_disparity ? &disparity : nullptr);  // without: depth in place
  }
  if (return_disparity) return py::make_tuple(ToArray(depth), ToArray(disparity));
  return ToArray(depth);
}

constexpr const char* kRenderDoc = R"doc(
Render options: supersampling (s x s rays per pixel, 1..8), pattern_level (DN of a full dot on a white
surface), ambient (DN), blur_sigma (Gaussian optics blur, px; 0 = off), falloff (irradiance times cos(incidence)
(falloff_distance / range)^2), electrons_per_dn (shot noise Poisson(DN * gain) / gain; 0 = off), read_noise (DN),
noise_seed, num_threads (0 = all). Deterministic for a seed, any thread count. The GIL is released.)doc";

}  // namespace

void init_depth_structured_light(py::module_& m) {
  py::class_<Scene>(m, "Scene", R"doc(
A scene of planes and boxes (metres, world frame) with a ray caster: ground truth for the speckle simulator.
add_plane(normal, offset): the plane normal . X = offset. add_box(size, center | pose): a solid box with full
edge lengths `size`, axis-aligned at `center` or placed by `pose` (world_from_box, a Rigid3).
)doc")
      .def(py::init<>())
      .def(
          "add_plane",
          [](Scene& s, py::handle normal, double offset, double albedo) -> Scene& {
            return s.AddPlane({AsVector3(normal, "normal"), offset, albedo});
          },
          py::arg("normal"), py::arg("offset"), py::arg("albedo") = 1.0, py::return_value_policy::reference_internal)
      .def(
          "add_box",
          [](Scene& s, py::handle size, py::handle center, py::handle pose, double albedo) -> Scene& {
            if (!center.is_none() && !pose.is_none()) throw InvalidArgument("center: give center or pose, not both");
            SceneBox b;
            b.size = AsVector3(size, "size");
            if (!center.is_none()) b.world_from_box.t = AsVector3(center, "center");
            if (!pose.is_none()) b.world_from_box = PoseOrIdentity(pose, "pose");
            b.albedo = albedo;
            return s.AddBox(b);
          },
          py::arg("size"), py::arg("center") = py::none(), py::arg("pose") = py::none(), py::arg("albedo") = 1.0,
          py::return_value_policy::reference_internal)
      .def_property_readonly("num_planes", [](const Scene& s) { return s.planes().size(); })
      .def_property_readonly("num_boxes", [](const Scene& s) { return s.boxes().size(); })
      .def(
          "render_depth",
          [](const Scene& s, const CameraModel& camera, py::handle cam_from_world) {
            const Rigid3d pose = PoseOrIdentity(cam_from_world, "cam_from_world");
            cv::Mat depth;
            {
              py::gil_scoped_release release;
              depth = RenderDepth(s, camera, pose);
            }
            return ToArray(depth);
          },
          py::arg("camera"), py::arg("cam_from_world") = py::none(),
          "Depth along the optical axis (float32 (H, W) metres, NaN where nothing is hit) through each pixel centre "
          "of any CameraModel placed by cam_from_world (a Rigid3; None = identity). The GIL is released.")
      .def("__repr__", [](const Scene& s) {
        return "Scene(planes=" + std::to_string(s.planes().size()) + ", boxes=" + std::to_string(s.boxes().size()) +
               ")";
      });

  py::class_<SpeckleProjector>(m, "SpeckleProjector", R"doc(
A Kinect-like speckle projector beside an IR camera: a pinhole projector `baseline` m along the IR camera's +x
(negative: -x) with the camera's focal length and rows, wide enough to cover the IR image for depths >= z_min,
projecting grey Gaussian dots (dot_density per projector pixel, radius dot_sigma px, peaks uniform in
[min_brightness, 1]) drawn from `seed`. camera: the IR CameraModel (default: 640x480 pinhole, f = 580 px).
)doc")
      .def(py::init([](py::object camera, double baseline, double z_min, std::uint64_t seed, double dot_density,
                       double dot_sigma, double min_brightness, int oversampling) {
             SpecklePatternOptions p;
             p.seed = seed;
             p.dot_density = dot_density;
             p.dot_sigma = dot_sigma;
             p.min_brightness = min_brightness;
             p.oversampling = oversampling;
             CameraModel ir = KinectIrCamera();
             if (!camera.is_none()) {
               try {
                 ir = camera.cast<CameraModel>();
               } catch (const py::cast_error&) {
                 throw py::type_error("camera: expected a stereorig.CameraModel or None");
               }
             }
             py::gil_scoped_release release;
             return SpeckleProjector(ir, baseline, z_min, p);
           }),
           py::arg("camera") = py::none(), py::arg("baseline") = 0.075, py::arg("z_min") = 0.4, py::arg("seed") = 1,
           py::arg("dot_density") = SpecklePatternOptions().dot_density,
           py::arg("dot_sigma") = SpecklePatternOptions().dot_sigma,
           py::arg("min_brightness") = SpecklePatternOptions().min_brightness,
           py::arg("oversampling") = SpecklePatternOptions().oversampling)
      .def_property_readonly("camera", &SpeckleProjector::ir, "The IR camera.")
      .def_property_readonly("projector", &SpeckleProjector::projector, "The projector's pinhole intrinsics.")
      .def_property_readonly("projector_from_ir", &SpeckleProjector::projector_from_ir)
      .def_property_readonly(
          "baseline", [](const SpeckleProjector& p) { return p.centre_in_ir().x(); },
          "The projector centre's x in the IR frame, metres.")
      .def_property_readonly("focal", [](const SpeckleProjector& p) { return p.ir().fx(); })
      .def_property_readonly("num_dots", &SpeckleProjector::num_dots)
      .def_property_readonly("seed", [](const SpeckleProjector& p) { return p.pattern_options().seed; })
      .def_property_readonly(
          "pattern", [](const SpeckleProjector& p) { return ToArray(p.pattern().clone()); },
          "The oversampled float32 dot raster (a copy).")
      .def("__repr__", [](const SpeckleProjector& p) {
        return "SpeckleProjector(baseline=" + std::to_string(p.centre_in_ir().x()) +
               ", focal=" + std::to_string(p.ir().fx()) + ", size=(" + std::to_string(p.ir().width()) + ", " +
               std::to_string(p.ir().height()) + "), dots=" + std::to_string(p.num_dots()) +
               ", seed=" + std::to_string(p.pattern_options().seed) + ")";
      });

  m.def(
      "simulate_speckle",
      [](const Scene& scene, const SpeckleProjector& projector, py::handle ir_from_world, int supersampling,
         double pattern_level, double ambient, double blur_sigma, bool falloff, double falloff_distance,
         double electrons_per_dn, double read_noise, std::uint64_t noise_seed, int num_threads) {
        const Rigid3d pose = PoseOrIdentity(ir_from_world, "ir_from_world");
        const SpeckleRenderOptions o =
            RenderOptions(supersampling, pattern_level, ambient, blur_sigma, falloff, falloff_distance,
                          electrons_per_dn, read_noise, noise_seed, num_threads);
        SpeckleFrame f;
        {
          py::gil_scoped_release release;
          f = SimulateSpeckle(scene, projector, pose, o);
        }
        return py::make_tuple(ToArray(f.ir), ToArray(f.depth), ToArray(f.lit));
      },
      py::arg("scene"), py::arg("projector"), py::arg("ir_from_world") = py::none(),
      py::arg("supersampling") = SpeckleRenderOptions().supersampling,
      py::arg("pattern_level") = SpeckleRenderOptions().pattern_level,
      py::arg("ambient") = SpeckleRenderOptions().ambient, py::arg("blur_sigma") = SpeckleRenderOptions().blur_sigma,
      py::arg("falloff") = false, py::arg("falloff_distance") = SpeckleRenderOptions().falloff_distance,
      py::arg("electrons_per_dn") = SpeckleRenderOptions().electrons_per_dn, py::arg("read_noise") = 0.0,
      py::arg("noise_seed") = 1, py::arg("num_threads") = 0,
      (std::string("(ir uint8 (H, W), depth float32 (H, W) metres NaN = no surface, lit uint8 (H, W) 255 where the "
                   "pattern reaches the pixel's scene point) of `scene` seen by projector.camera at ir_from_world "
                   "(None = identity).") +
       kRenderDoc)
          .c_str());

  m.def(
      "speckle_reference",
      [](const SpeckleProjector& projector, double z0, bool noise, int supersampling, double pattern_level,
         double ambient, double blur_sigma, bool falloff, double falloff_distance, double electrons_per_dn,
         double read_noise, std::uint64_t noise_seed, int num_threads) {
        const SpeckleRenderOptions o =
            RenderOptions(supersampling, pattern_level, ambient, blur_sigma, falloff, falloff_distance,
                          electrons_per_dn, read_noise, noise_seed, num_threads);
        cv::Mat ref;
        {
          py::gil_scoped_release release;
          ref = SpeckleReference(projector, z0, o, noise);
        }
        return ToArray(ref);
      },
      py::arg("projector"), py::arg("z0") = 1.0, py::arg("noise") = false,
      py::arg("supersampling") = SpeckleRenderOptions().supersampling,
      py::arg("pattern_level") = SpeckleRenderOptions().pattern_level,
      py::arg("ambient") = SpeckleRenderOptions().ambient, py::arg("blur_sigma") = SpeckleRenderOptions().blur_sigma,
      py::arg("falloff") = false, py::arg("falloff_distance") = SpeckleRenderOptions().falloff_distance,
      py::arg("electrons_per_dn") = SpeckleRenderOptions().electrons_per_dn, py::arg("read_noise") = 0.0,
      py::arg("noise_seed") = 1, py::arg("num_threads") = 0,
      (std::string("The reference image (uint8 (H, W)): the pattern on a white fronto-parallel plane at z0 metres, "
                   "rendered by the same camera; noise-free unless noise=True.") +
       kRenderDoc)
          .c_str());

  py::class_<SpeckleDecoder>(m, "SpeckleDecoder", R"doc(
Speckle decoder: matches an IR image against the reference image along rows (IR = left, reference = right) with
StereoBlockMatcher (method="block", the fast path) or StereoSGM (method="sgm") over the disparities of depths
[z_min, z_max], then 1/Z = 1/Z0 + d/(f b) (d = x_ir - x_ref > 0 nearer than z0; b > 0: projector on the IR
camera's +x side). Both images are first contrast-normalized, (I - mean) / (std + normalize_eps) over
normalize_window px (0 = off), so albedo, falloff and ambient light do not bias the match. Build once per
stream: the matcher's buffers are reused.
)doc")
      .def(py::init([](double f, double b, double z0, const std::string& method, double z_min, double z_max,
                       int block_size, py::handle census, int paths, int p1, int p2, double uniqueness, double lr_check,
                       bool subpixel, int speckle_size, double speckle_range, int normalize_window,
                       double normalize_eps, int num_threads) {
             return SpeckleDecoder(
                 {f, b, z0},
                 DecodeOptions(method, z_min, z_max, block_size, census, paths, p1, p2, uniqueness, lr_check, subpixel,
                               speckle_size, speckle_range, normalize_window, normalize_eps, num_threads));
           }),
           py::arg("f") = 580.0, py::arg("b") = 0.075, py::arg("z0") = 1.0, py::arg("method") = "block",
           py::arg("z_min") = SpeckleDecodeOptions().z_min, py::arg("z_max") = SpeckleDecodeOptions().z_max,
           py::arg("block_size") = SpeckleDecodeOptions::DefaultBlock().block_size,
           py::arg("census") = py::make_tuple(SpeckleDecodeOptions::DefaultSGM().census_width,
                                              SpeckleDecodeOptions::DefaultSGM().census_height),
           py::arg("paths") = SpeckleDecodeOptions::DefaultSGM().paths,
           py::arg("p1") = SpeckleDecodeOptions::DefaultSGM().p1, py::arg("p2") = SpeckleDecodeOptions::DefaultSGM().p2,
           py::arg("uniqueness") = SpeckleDecodeOptions::DefaultBlock().uniqueness,
           py::arg("lr_check") = SpeckleDecodeOptions::DefaultBlock().lr_check, py::arg("subpixel") = true,
           py::arg("speckle_size") = SpeckleDecodeOptions::DefaultBlock().speckle_size,
           py::arg("speckle_range") = SpeckleDecodeOptions::DefaultBlock().speckle_range,
           py::arg("normalize_window") = SpeckleDecodeOptions().normalize_window,
           py::arg("normalize_eps") = SpeckleDecodeOptions().normalize_eps, py::arg("num_threads") = 0)
      .def("decode", &DecodeWith, py::arg("ir"), py::arg("reference"), py::arg("return_disparity") = false,
           "Depth float32 (H, W) metres, NaN where the pattern is not matched; with return_disparity=True "
           "(depth, disparity px). ir, reference: (H, W) uint8/uint16 of one shape, read without copying when rows "
           "are contiguous. The GIL is released.")
      .def_property_readonly("f", [](const SpeckleDecoder& d) { return d.geometry().focal; })
      .def_property_readonly("b", [](const SpeckleDecoder& d) { return d.geometry().baseline; })
      .def_property_readonly("z0", [](const SpeckleDecoder& d) { return d.geometry().z0; })
      .def_property_readonly(
          "method",
          [](const SpeckleDecoder& d) { return d.options().method == SpeckleMatcher::kBlock ? "block" : "sgm"; })
      .def_property_readonly("z_min", [](const SpeckleDecoder& d) { return d.options().z_min; })
      .def_property_readonly("z_max", [](const SpeckleDecoder& d) { return d.options().z_max; })
      .def_property_readonly("min_disparity", &SpeckleDecoder::min_disparity)
      .def_property_readonly("num_disparities", &SpeckleDecoder::num_disparities);

  m.def(
      "kinect_raw_to_depth_image",
      [](py::handle raw) {
        py::object keep;
        const cv::Mat r = AsImage(raw, "raw", &keep);
        cv::Mat out;
        {
          py::gil_scoped_release release;
          out = KinectRawToDepth(r);
        }
        return ToArray(out);
      },
      py::arg("raw"), "uint16 (H, W) raw 11-bit Kinect disparity -> float32 metres (NaN = none).");
  m.def(
      "depth_to_kinect_raw_image",
      [](py::handle depth) {
        py::object keep;
        const cv::Mat d = AsImage(depth, "depth", &keep);
        cv::Mat out;
        {
          py::gil_scoped_release release;
          out = DepthToKinectRaw(d);
        }
        return ToArray(out);
      },
      py::arg("depth"), "float32 (H, W) metres (NaN or 0 = none) -> uint16 raw 11-bit Kinect disparity (2047 = none).");
  m.def("kinect_raw_to_depth_scalar", [](double raw) { return KinectRawToDepth(raw); }, py::arg("raw"));
  m.def("depth_to_kinect_raw_scalar", [](double z) { return DepthToKinectRaw(z); }, py::arg("z"));
  m.attr("KINECT_RAW_C1") = KinectRawModel().c1;
  m.attr("KINECT_RAW_C0") = KinectRawModel().c0;
}

}  // namespace stereorig::py_bindings
