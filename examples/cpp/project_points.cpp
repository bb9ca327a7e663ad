// Loads a calibration file (or uses the lecture's camera), projects a point, unprojects it back, and
// undistorts nothing else: the smallest useful program against the installed stereorig package.
#include <stereorig/camera/camera_model.h>
#include <stereorig/camera/io.h>
#include <stereorig/camera/rigid3.h>
#include <stereorig/core/error.h>
#include <stereorig/version.h>
#include <cstdio>

int main(int argc, char** argv) {
  using namespace stereorig;
  try {
    CameraModel camera;
    if (argc > 1) {
      camera = LoadCamera(argv[1]);
    } else {
      Eigen::Matrix3d K;
      K << 525, 0, 320, 0, 525, 240, 0, 0, 1;
      camera = CameraModel::FromK(ModelId::kPinhole, K, {}, 640, 480);
    }
    // The lecture's exercise: the camera moved 0.1 m along +y and 1 m along -z.
    const Eigen::Vector3d point_world(1.2, 4.5, 0.6);
    const Rigid3d cam_from_world(Eigen::Matrix3d::Identity(), -Eigen::Vector3d(0.0, 0.1, -1.0));
    Eigen::Vector2d uv;
    if (!camera.Project(cam_from_world * point_world, &uv)) {
      std::fprintf(stderr, "point is behind the camera\n");
      return 1;
    }
    Eigen::Vector3d ray;
    if (!camera.Unproject(uv, &ray)) return 1;
    std::printf("stereorig %s, %s camera %dx%d\n", STEREORIG_VERSION, camera.model_name(), camera.width(),
                camera.height());
    std::printf("pixel %.6f %.6f\nray %.9f %.9f %.9f\n", uv.x(), uv.y(), ray.x(), ray.y(), ray.z());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
