// Scene primitives and the ray caster: analytic ray-plane and ray-box (slab) intersections.
#include "stereorig/depth/scene.h"

#include <cmath>
#include <limits>

#include "stereorig/core/error.h"
#include "stereorig/core/parallel.h"

namespace stereorig {
namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Entry and exit parameters of a ray through an axis-aligned box of half sizes h centred at the origin;
// false when the ray misses it. `axis` gets the axis of the entry face, `sign` its side.
bool SlabInterval(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h, double* t_enter,
                  double* t_exit, int* axis, double* sign) {
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  int a0 = 0;
  double s0 = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (o[i] < -h[i] || o[i] > h[i]) return false;
      continue;
    }
    const double inv = 1.0 / d[i];
    double ta = (-h[i] - o[i]) * inv, tb = (h[i] - o[i]) * inv;
    double s = -1.0;  // entering through the -h face when moving in +d
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1.0;
    }
    if (ta > t0) {
      t0 = ta;
      a0 = i;
      s0 = s;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  *t_enter = t0;
  *t_exit = t1;
  *axis = a0;
  *sign = s0;
  return true;
}

}  // namespace

Scene& Scene::AddPlane(const ScenePlane& plane) {
  const double n = plane.normal.norm();
  Require(Finite(plane.normal) && n > 0.0, "normal", "expected a finite non-zero plane normal");
  Require(std::isfinite(plane.offset), "offset", "expected a finite plane offset");
  Require(plane.albedo >= 0.0 && plane.albedo <= 1.0, "albedo", "expected a value in [0, 1]");
  ScenePlane p = plane;
  p.normal /= n;
  p.offset /= n;
  planes_.push_back(p);
  return *this;
}

Scene& Scene::AddBox(const SceneBox& box) {
  Require(Finite(box.size) && box.size.minCoeff() > 0.0, "size", "expected three positive finite edge lengths");
  Require(box.world_from_box.R.allFinite() && Finite(box.world_from_box.t) &&
              (box.world_from_box.R.transpose() * box.world_from_box.R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
              box.world_from_box.R.determinant() > 0.0,
          "pose", "expected a rigid pose (orthonormal rotation, finite translation)");
  Require(box.albedo >= 0.0 && box.albedo <= 1.0, "albedo", "expected a value in [0, 1]");
  boxes_.push_back(box);
  return *this;
}

bool Scene::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min, double t_max,
                      SceneHit* hit) const {
  double best = t_max;
  bool found = false;
  for (const ScenePlane& p : planes_) {
    const double denom = p.normal.dot(direction);
    if (denom == 0.0) continue;
    const double t = (p.offset - p.normal.dot(origin)) / denom;
    if (t > t_min && t < best) {
      best = t;
      found = true;
      hit->normal = denom < 0.0 ? p.normal : Eigen::Vector3d(-p.normal);
      hit->albedo = p.albedo;
    }
  }
  for (const SceneBox& b : boxes_) {
    const Eigen::Matrix3d& R = b.world_from_box.R;
    const Eigen::Vector3d o = R.transpose() * (origin - b.world_from_box.t), d = R.transpose() * direction;
    double t0, t1, sign;
    int axis;
    if (!SlabInterval(o, d, 0.5 * b.size, &t0, &t1, &axis, &sign)) continue;
    // From outside the entry face is seen; a ray starting inside the solid sees nothing of this box.
    if (t0 > t_min && t0 < best) {
      best = t0;
      found = true;
      hit->normal = sign * R.col(axis);
      hit->albedo = b.albedo;
    }
  }
  if (found) hit->t = best;
  return found;
}

bool Scene::Occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min,
                     double t_max) const {
  for (const ScenePlane& p : planes_) {
    const double denom = p.normal.dot(direction);
    if (denom == 0.0) continue;
    const double t = (p.offset - p.normal.dot(origin)) / denom;
    if (t > t_min && t < t_max) return true;
  }
  for (const SceneBox& b : boxes_) {
    const Eigen::Matrix3d& R = b.world_from_box.R;
    const Eigen::Vector3d o = R.transpose() * (origin - b.world_from_box.t), d = R.transpose() * direction;
    double t0, t1, sign;
    int axis;
    if (!SlabInterval(o, d, 0.5 * b.size, &t0, &t1, &axis, &sign)) continue;
    if (t1 > t_min && t0 < t_max) return true;  // the segment runs through the solid
  }
  return false;
}

cv::Mat RenderDepth(const Scene& scene, const CameraModel& camera, const Rigid3d& cam_from_world) {
  Require(camera.width() > 0 && camera.height() > 0, "camera", "expected a camera with a positive image size");
  cv::Mat depth(camera.height(), camera.width(), CV_32FC1);
  const Eigen::Vector3d origin = cam_from_world.InverseOrigin();
  const Eigen::Matrix3d world_from_cam = cam_from_world.R.transpose();
  ParallelRows(depth.rows, 0, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      float* row = depth.ptr<float>(y);
      for (int x = 0; x < depth.cols; ++x) {
        Eigen::Vector3d ray;
        SceneHit hit;
        // ray = (x', y', 1) in the camera frame, so the hit parameter t is the camera-frame depth.
        row[x] =
            camera.Unproject(Eigen::Vector2d(x, y), &ray) &&
                    scene.Intersect(origin, world_from_cam * ray, 0.0, std::numeric_limits<double>::infinity(), &hit)
                ? static_cast<float>(hit.t)
                : std::numeric_limits<float>::quiet_NaN();
      }
    }
  });
  return depth;
}

}  // namespace stereorig
