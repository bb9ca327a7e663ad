// The IR camera's view of the projected pattern: supersampled ray casting, shadows, blur, shot noise.
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "counter_rng.h"
#include "stereorig/core/error.h"
#include "stereorig/core/parallel.h"
#include "stereorig/depth/speckle_simulator.h"

namespace stereorig {
namespace {

void CheckRender(const SpeckleRenderOptions& o) {
  Require(o.supersampling >= 1 && o.supersampling <= 8, "supersampling",
          "expected 1..8 rays per pixel and axis, got " + std::to_string(o.supersampling));
  Require(std::isfinite(o.pattern_level) && o.pattern_level >= 0.0, "pattern_level",
          "expected a non-negative DN level");
  Require(std::isfinite(o.ambient) && o.ambient >= 0.0, "ambient", "expected a non-negative DN level");
  Require(std::isfinite(o.blur_sigma) && o.blur_sigma >= 0.0 && o.blur_sigma <= 10.0, "blur_sigma",
          "expected a blur in [0, 10] pixels");
  Require(std::isfinite(o.falloff_distance) && o.falloff_distance > 0.0, "falloff_distance",
          "expected a positive distance in metres");
  Require(std::isfinite(o.electrons_per_dn) && o.electrons_per_dn >= 0.0, "electrons_per_dn",
          "expected a non-negative gain (0 = no shot noise)");
  Require(std::isfinite(o.read_noise) && o.read_noise >= 0.0, "read_noise", "expected a non-negative DN sigma");
}

// The scene in the IR camera frame, so camera rays start at the origin and the hit parameter is the depth.
Scene InIrFrame(const Scene& scene, const Rigid3d& ir_from_world) {
  Scene out;
  for (const ScenePlane& p : scene.planes()) {
    ScenePlane q = p;
    q.normal = ir_from_world.R * p.normal;
    q.offset = p.offset + q.normal.dot(ir_from_world.t);
    out.AddPlane(q);
  }
  for (const SceneBox& b : scene.boxes()) {
    SceneBox q = b;
    q.world_from_box = ir_from_world * b.world_from_box;
    out.AddBox(q);
  }
  return out;
}

struct Shade {
  double radiance = 0.0;  // DN before blur and noise
  bool surface = false;
  bool lit = false;
  double depth = 0.0;
};

class Renderer {
 public:
  Renderer(const Scene& scene, const SpeckleProjector& projector, const SpeckleRenderOptions& o)
      : scene_(scene),
        proj_(projector),
        o_(o),
        centre_(projector.centre_in_ir()),
        pinhole_(projector.ir().model() == ModelId::kPinhole) {}

  // The ray (x', y', 1) of IR pixel coordinates (u, v); false where the camera has none.
  bool Ray(double u, double v, Eigen::Vector3d* ray) const {
    const CameraModel& c = proj_.ir();
    if (pinhole_) {
      *ray = Eigen::Vector3d((u - c.cx()) / c.fx(), (v - c.cy()) / c.fy(), 1.0);
      return true;
    }
    return c.Unproject(Eigen::Vector2d(u, v), ray);
  }

  Shade Cast(double u, double v) const {
    Shade s;
    Eigen::Vector3d ray;
    SceneHit hit;
    if (!Ray(u, v, &ray) || !scene_.Intersect(Eigen::Vector3d::Zero(), ray, 0.0, kInf, &hit)) return s;
    s.surface = true;
    s.depth = hit.t;
    const Eigen::Vector3d p = hit.t * ray;
    double light = 0.0;
    const Eigen::Vector3d to_proj = centre_ - p;
    const double range = to_proj.norm();
    const double cos_inc = hit.normal.dot(to_proj) / range;  // hit.normal faces the camera
    if (cos_inc > 0.0 && !scene_.Occluded(p, to_proj, 1e-7, 1.0)) {
      const Eigen::Vector3d q = proj_.projector_from_ir() * p;
      Eigen::Vector2d uv;
      float value;
      if (q.z() > 0.0 && proj_.projector().Project(q, &uv) && proj_.Sample(uv.x(), uv.y(), &value)) {
        s.lit = true;
        const double falloff =
            o_.falloff ? cos_inc * (o_.falloff_distance / range) * (o_.falloff_distance / range) : 1.0;
        light = o_.pattern_level * value * falloff;
      }
    }
    s.radiance = hit.albedo * (o_.ambient + light);
    return s;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  const Scene& scene_;
  const SpeckleProjector& proj_;
  const SpeckleRenderOptions& o_;
  const Eigen::Vector3d centre_;
  const bool pinhole_;
};

SpeckleFrame Render(const Scene& scene_ir, const SpeckleProjector& projector, const SpeckleRenderOptions& o,
                    bool noise) {
  const int w = projector.ir().width(), h = projector.ir().height(), s = o.supersampling;
  SpeckleFrame frame;
  cv::Mat radiance(h, w, CV_32FC1);
  frame.depth.create(h, w, CV_32FC1);
  frame.lit.create(h, w, CV_8UC1);
  const Renderer renderer(scene_ir, projector, o);
  // For an odd s the middle sub-pixel's offset ((s - 1) / 2 + 0.5) / s - 0.5 is exactly 0: that sample is the
  // centre ray, cast once.
  const int middle = s % 2 == 1 ? (s - 1) / 2 : -1;
  ParallelRows(h, o.num_threads, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      float* rad = radiance.ptr<float>(y);
      float* dep = frame.depth.ptr<float>(y);
      uint8_t* lit = frame.lit.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        const Shade centre = renderer.Cast(x, y);  // ground truth at the pixel centre
        dep[x] = centre.surface ? static_cast<float>(centre.depth) : std::numeric_limits<float>::quiet_NaN();
        lit[x] = centre.lit ? 255 : 0;
        double sum = 0.0;
        for (int j = 0; j < s; ++j)
          for (int i = 0; i < s; ++i)
            sum += i == middle && j == middle
                       ? centre.radiance
                       : renderer.Cast(x + (i + 0.5) / s - 0.5, y + (j + 0.5) / s - 0.5).radiance;
        rad[x] = static_cast<float>(sum / (s * s));
      }
    }
  });
  if (o.blur_sigma > 0.0)
    cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), o.blur_sigma, o.blur_sigma, cv::BORDER_REPLICATE);
  frame.ir.create(h, w, CV_8UC1);
  const bool shot = noise && o.electrons_per_dn > 0.0, read = noise && o.read_noise > 0.0;
  ParallelRows(h, o.num_threads, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const float* rad = radiance.ptr<float>(y);
      uint8_t* out = frame.ir.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        double v = rad[x];
        if (shot || read) {
          speckle_detail::CounterRng rng(o.noise_seed, static_cast<std::uint64_t>(y) * w + x);
          if (shot) v = rng.Poisson(v * o.electrons_per_dn) / o.electrons_per_dn;
          if (read) v += o.read_noise * rng.Normal();
        }
        out[x] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
    }
  });
  return frame;
}

}  // namespace

SpeckleFrame SimulateSpeckle(const Scene& scene, const SpeckleProjector& projector, const Rigid3d& ir_from_world,
                             const SpeckleRenderOptions& options) {
  CheckRender(options);
  Require(ir_from_world.R.allFinite() && ir_from_world.t.allFinite() &&
              (ir_from_world.R.transpose() * ir_from_world.R - Eigen::Matrix3d::Identity()).norm() < 1e-6,
          "ir_from_world", "expected a rigid pose");
  return Render(InIrFrame(scene, ir_from_world), projector, options, true);
}

cv::Mat SpeckleReference(const SpeckleProjector& projector, double z0, const SpeckleRenderOptions& options,
                         bool noise) {
  CheckRender(options);
  Require(std::isfinite(z0) && z0 > 0.0, "z0", "expected a positive reference distance in metres");
  Scene plane;
  plane.AddPlane({Eigen::Vector3d::UnitZ(), z0, 1.0});
  return Render(plane, projector, options, noise).ir;
}

}  // namespace stereorig
