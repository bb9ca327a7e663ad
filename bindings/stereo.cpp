// Python bindings of the stereo layer: StereoSGM, StereoBlockMatcher, reproject_image_to_3d.
#include <pybind11/stl.h>

#include "arrays.h"
#include "modules.h"
#include "stereorig/stereo/reproject.h"
#include "stereorig/stereo/sgm.h"

namespace stereorig::py_bindings {
namespace {

// The matchers take integer intensities only: grey (H, W) or colour (H, W, 3), uint8 or uint16.
constexpr ImageSpec kStereoImage{kImageU8 | kImageU16, kOneChannel | (1u << 3)};

py::object Run(const std::function<StereoResult(const cv::Mat&, const cv::Mat&, int)>& compute, py::handle left,
               py::handle right, bool return_confidence) {
  py::object keep_l, keep_r;
  const cv::Mat l = AsImage(left, "left", &keep_l, kStereoImage);
  const cv::Mat r = AsImage(right, "right", &keep_r, kStereoImage);
  StereoResult result;
  {
    py::gil_scoped_release release;
    result = compute(l, r, return_confidence ? kStereoConfidence : 0);
  }
  if (return_confidence) return py::make_tuple(ToArray(result.disparity), ToArray(result.confidence));
  return ToArray(result.disparity);
}

std::pair<int, int> CensusSize(py::handle census) {
  try {
    const auto t = census.cast<std::pair<int, int>>();
    return t;
  } catch (const py::cast_error&) {
    throw py::value_error("census: expected a (width, height) pair of odd ints, e.g. (9, 7)");
  }
}

void SetMatchOptions(StereoMatchOptions* o, int min_disparity, int num_disparities, double uniqueness, double lr_check,
                     bool subpixel, int speckle_size, double speckle_range, bool fill, int num_threads,
                     const std::string& simd) {
  o->min_disparity = min_disparity;
  o->num_disparities = num_disparities;
  o->uniqueness = uniqueness;
  o->lr_check = lr_check;
  o->subpixel = subpixel;
  o->speckle_size = speckle_size;
  o->speckle_range = speckle_range;
  o->fill = fill;
  o->num_threads = num_threads;
  o->simd = simd;
}

template <typename Cls, typename Options>
void AddMatchProperties(Cls& cls) {
  cls.def_property_readonly("min_disparity", [](const typename Cls::type& m) { return m.options().min_disparity; })
      .def_property_readonly("num_disparities", [](const typename Cls::type& m) { return m.options().num_disparities; })
      .def_property_readonly("uniqueness", [](const typename Cls::type& m) { return m.options().uniqueness; })
      .def_property_readonly("lr_check", [](const typename Cls::type& m) { return m.options().lr_check; })
      .def_property_readonly("subpixel", [](const typename Cls::type& m) { return m.options().subpixel; })
      .def_property_readonly("speckle_size", [](const typename Cls::type& m) { return m.options().speckle_size; })
      .def_property_readonly("speckle_range", [](const typename Cls::type& m) { return m.options().speckle_range; })
      .def_property_readonly("fill", [](const typename Cls::type& m) { return m.options().fill; })
      .def_property_readonly("num_threads", [](const typename Cls::type& m) { return m.options().num_threads; })
      .def_property_readonly("simd", [](const typename Cls::type& m) { return m.options().simd; });
}

constexpr const char* kComputeDoc =
    "Disparity of a rectified pair: float32 (H, W), NaN where there is no value (with fill=True only where no "
    "pixel of the row or image has one). left/right: grey (H, W) or RGB (H, W, 3) uint8/uint16 of equal shape and "
    "dtype, read without copying when rows are contiguous. With return_confidence=True returns (disparity, "
    "confidence), confidence in [0, 1] (1 - best / second best cost; 0 where invalid or filled). The GIL is "
    "released while matching.";

}  // namespace

void init_stereo(py::module_& m) {
  py::class_<StereoSGM> sgm(m, "StereoSGM", R"doc(
Semi-global matcher for rectified pairs: census cost (census=(width, height), 9x7 or 5x5 typical; an optional
intensity term intensity_weight/16 * min(|IL - IR|, intensity_truncation)), aggregation over paths=4, 5 or 8
with penalties p1 and p2 (p2 / (1 + |dI| / p2_gradient) along intensity edges; p2_gradient=0: constant),
winner-take-all, uniqueness ratio, left-right check (lr_check px; < 0 off), sub-pixel refinement, speckle
filter (regions under speckle_size px within speckle_range px) and, with fill=True, hole filling from the
background side. Disparities d in [min_disparity, min_disparity + num_disparities): left x matches right x - d.
Results are identical for every num_threads (0 = all cores) and simd level (stereo_simd_targets()).
)doc");
  sgm.def(py::init([](int min_disparity, int num_disparities, int paths, py::handle census, int p1, int p2,
                      int p2_gradient, int intensity_weight, int intensity_truncation, double uniqueness,
                      double lr_check, bool subpixel, int speckle_size, double speckle_range, bool fill,
                      int num_threads, const std::string& simd) {
            StereoSGMOptions o;
            SetMatchOptions(&o, min_disparity, num_disparities, uniqueness, lr_check, subpixel, speckle_size,
                            speckle_range, fill, num_threads, simd);
            const auto [cw, ch] = CensusSize(census);
            o.paths = paths;
            o.census_width = cw;
            o.census_height = ch;
            o.p1 = p1;
            o.p2 = p2;
            o.p2_gradient = p2_gradient;
            o.intensity_weight = intensity_weight;
            o.intensity_truncation = intensity_truncation;
            return StereoSGM(o);
          }),
          py::arg("min_disparity") = 0, py::arg("num_disparities") = 64, py::arg("paths") = 8,
          py::arg("census") = py::make_tuple(9, 7), py::arg("p1") = StereoSGMOptions().p1,
          py::arg("p2") = StereoSGMOptions().p2, py::arg("p2_gradient") = StereoSGMOptions().p2_gradient,
          py::arg("intensity_weight") = 0, py::arg("intensity_truncation") = StereoSGMOptions().intensity_truncation,
          py::arg("uniqueness") = StereoMatchOptions().uniqueness, py::arg("lr_check") = 1.0,
          py::arg("subpixel") = true, py::arg("speckle_size") = StereoMatchOptions().speckle_size,
          py::arg("speckle_range") = StereoMatchOptions().speckle_range, py::arg("fill") = true,
          py::arg("num_threads") = 0, py::arg("simd") = "auto")
      .def(
          "compute",
          [](const StereoSGM& s, py::handle left, py::handle right, bool return_confidence) {
            return Run([&s](const cv::Mat& l, const cv::Mat& r, int f) { return s.Compute(l, r, f); }, left, right,
                       return_confidence);
          },
          py::arg("left"), py::arg("right"), py::arg("return_confidence") = false, kComputeDoc)
      .def_property_readonly("paths", [](const StereoSGM& s) { return s.options().paths; })
      .def_property_readonly(
          "census",
          [](const StereoSGM& s) { return py::make_tuple(s.options().census_width, s.options().census_height); })
      .def_property_readonly("p1", [](const StereoSGM& s) { return s.options().p1; })
      .def_property_readonly("p2", [](const StereoSGM& s) { return s.options().p2; })
      .def_property_readonly("p2_gradient", [](const StereoSGM& s) { return s.options().p2_gradient; })
      .def_property_readonly("intensity_weight", [](const StereoSGM& s) { return s.options().intensity_weight; })
      .def_property_readonly("intensity_truncation",
                             [](const StereoSGM& s) { return s.options().intensity_truncation; })
      .def("__repr__", [](const StereoSGM& s) {
        const auto& o = s.options();
        return "StereoSGM(min_disparity=" + std::to_string(o.min_disparity) +
               ", num_disparities=" + std::to_string(o.num_disparities) + ", paths=" + std::to_string(o.paths) +
               ", census=(" + std::to_string(o.census_width) + ", " + std::to_string(o.census_height) +
               "), p1=" + std::to_string(o.p1) + ", p2=" + std::to_string(o.p2) +
               ", fill=" + (o.fill ? "True" : "False") + ")";
      });
  AddMatchProperties<decltype(sgm), StereoSGMOptions>(sgm);

  py::class_<StereoBlockMatcher> bm(m, "StereoBlockMatcher", R"doc(
Block matcher for rectified pairs: sum of absolute differences over block_size x block_size (odd, 3..15),
then the same winner-take-all and post-processing as StereoSGM (uniqueness, lr_check, sub-pixel, speckles,
fill). A baseline and a matcher for very small CPUs.
)doc");
  bm.def(py::init([](int min_disparity, int num_disparities, int block_size, double uniqueness, double lr_check,
                     bool subpixel, int speckle_size, double speckle_range, bool fill, int num_threads,
                     const std::string& simd) {
           StereoBlockOptions o;
           SetMatchOptions(&o, min_disparity, num_disparities, uniqueness, lr_check, subpixel, speckle_size,
                           speckle_range, fill, num_threads, simd);
           o.block_size = block_size;
           return StereoBlockMatcher(o);
         }),
         py::arg("min_disparity") = 0, py::arg("num_disparities") = 64, py::arg("block_size") = 9,
         py::arg("uniqueness") = StereoMatchOptions().uniqueness, py::arg("lr_check") = 1.0, py::arg("subpixel") = true,
         py::arg("speckle_size") = StereoMatchOptions().speckle_size,
         py::arg("speckle_range") = StereoMatchOptions().speckle_range, py::arg("fill") = true,
         py::arg("num_threads") = 0, py::arg("simd") = "auto")
      .def(
          "compute",
          [](const StereoBlockMatcher& s, py::handle left, py::handle right, bool return_confidence) {
            return Run([&s](const cv::Mat& l, const cv::Mat& r, int f) { return s.Compute(l, r, f); }, left, right,
                       return_confidence);
          },
          py::arg("left"), py::arg("right"), py::arg("return_confidence") = false, kComputeDoc)
      .def_property_readonly("block_size", [](const StereoBlockMatcher& s) { return s.options().block_size; })
      .def("__repr__", [](const StereoBlockMatcher& s) {
        const auto& o = s.options();
        return "StereoBlockMatcher(min_disparity=" + std::to_string(o.min_disparity) +
               ", num_disparities=" + std::to_string(o.num_disparities) +
               ", block_size=" + std::to_string(o.block_size) + ", fill=" + (o.fill ? "True" : "False") + ")";
      });
  AddMatchProperties<decltype(bm), StereoBlockOptions>(bm);

  m.def("stereo_simd_targets", &StereoSimdTargets,
        "SIMD code paths of the stereo matchers this CPU runs, best first; the last is the portable one.");
  m.def(
      "reproject_image_to_3d",
      [](py::handle disparity, py::handle Q) {
        py::object keep;
        const cv::Mat d = AsImage(disparity, "disparity", &keep);
        const Eigen::Matrix4d q = AsMatrix(Q, "Q", 4, 4);
        cv::Mat out;
        {
          py::gil_scoped_release release;
          out = ReprojectImageTo3D(d, q);
        }
        return ToArray(out);
      },
      py::arg("disparity"), py::arg("Q"),
      "(H, W, 3) float32 points (X, Y, Z) = (Q @ [x, y, d, 1]) dehomogenised, like cv2.reprojectImageTo3D; NaN where "
      "the disparity is NaN or W is 0. disparity: (H, W) float32. Q: the 4x4 reprojection matrix of the rectified "
      "pair.");
}

}  // namespace stereorig::py_bindings
