// Kalibr camchain.yaml:
//
//   cam0:
//     camera_model: pinhole
//     distortion_coeffs: [k1, k2, p1, p2]       (radtan; equidistant: k1..k4; none: [])
//     distortion_model: radtan | equidistant | none
//     intrinsics: [fu, fv, pu, pv]
//     resolution: [w, h]
//     rostopic: /cam0/image_raw               (optional, ignored; so is cam_overlaps)
//   cam1:
//     T_cn_cnm1: [[...], [...], [...], [0, 0, 0, 1]]   (camera 0 -> camera 1)
//     ...
//
// radtan is plumb_bob with k3 = 0, none is pinhole. T_cn_cnm1 of cam k+1 is cam_from_prev[k]. Cameras are
// named cam0, cam1, ... on load; on save the keys are cam0.. whatever the names, and the cameras'
// rectification/projection (ROS extras that Kalibr has no place for) are not written.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "io_formats.h"

namespace stereorig {
namespace io_internal {
namespace {

Rigid3d ReadTransform(const std::string& path, const std::string& key, const YAML::Node& n) {
  if (!n.IsSequence() || n.size() != 4) Fail(path, key, "expected a 4x4 matrix as a list of 4 rows");
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    const std::string row_key = key + "[" + std::to_string(r) + "]";
    const std::vector<double> row = YamlDoubleList(path, row_key, n[static_cast<std::size_t>(r)]);
    if (row.size() != 4) Fail(path, row_key, "expected 4 values, got " + std::to_string(row.size()));
    for (int c = 0; c < 4; ++c) T(r, c) = row[static_cast<std::size_t>(c)];
  }
  if (T(3, 0) != 0 || T(3, 1) != 0 || T(3, 2) != 0 || T(3, 3) != 1) Fail(path, key, "last row must be [0, 0, 0, 1]");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  CheckRotation(path, key, R);
  return Rigid3d(R, T.topRightCorner<3, 1>());
}

}  // namespace

Calibration LoadKalibr(const std::string& path, const YAML::Node& root) {
  // Collect camN keys; they must run cam0, cam1, ... without gaps.
  std::map<long long, std::string> keys;
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string k = it->first.Scalar();
    long long idx = -1;
    if (k.size() > 3 && k.compare(0, 3, "cam") == 0 && ParseInt(k.substr(3), &idx) && idx >= 0 &&
        k == "cam" + std::to_string(idx))
      keys[idx] = k;
  }
  if (keys.empty() || keys.begin()->first != 0) Fail(path, "cam0", "missing (a Kalibr camchain starts with cam0)");
  const long long n = static_cast<long long>(keys.size());
  if (keys.rbegin()->first != n - 1) {
    long long missing = 0;
    while (keys.count(missing)) ++missing;
    Fail(path, "cam" + std::to_string(missing),
         "missing (the file has cam" + std::to_string(keys.rbegin()->first) + ")");
  }

  Calibration calib;
  int with_transform = 0;
  std::string first_without;
  for (long long i = 0; i < n; ++i) {
    const std::string ck = "cam" + std::to_string(i);
    const YAML::Node cam = root[ck];
    if (!cam.IsMap()) Fail(path, ck, "expected a mapping");
    auto field = [&](const char* f) {
      if (!YamlHas(cam, f)) Fail(path, ck + "." + f, "missing (required)");
      return cam[f];
    };
    const std::string camera_model = YamlString(path, ck + ".camera_model", field("camera_model"));
    if (camera_model != "pinhole")
      Fail(path, ck + ".camera_model", "camera model '" + Excerpt(camera_model) + "' is not supported (only pinhole)");
    const std::vector<double> intr = YamlDoubleList(path, ck + ".intrinsics", field("intrinsics"));
    if (intr.size() != 4)
      Fail(path, ck + ".intrinsics", "expected 4 values [fu, fv, pu, pv], got " + std::to_string(intr.size()));
    const std::string dist_model = YamlString(path, ck + ".distortion_model", field("distortion_model"));
    std::vector<double> coeffs;
    if (YamlHas(cam, "distortion_coeffs"))
      coeffs = YamlDoubleList(path, ck + ".distortion_coeffs", cam["distortion_coeffs"]);
    const std::string count = std::to_string(coeffs.size());
    ModelId model = ModelId::kPinhole;
    if (dist_model == "radtan") {
      if (coeffs.size() != 4)
        Fail(path, ck + ".distortion_coeffs", "radtan takes 4 coefficients [k1, k2, p1, p2], got " + count);
      model = ModelId::kPlumbBob;
      coeffs.push_back(0.0);  // k3
    } else if (dist_model == "equidistant") {
      if (coeffs.size() != 4)
        Fail(path, ck + ".distortion_coeffs", "equidistant takes 4 coefficients [k1, k2, k3, k4], got " + count);
      model = ModelId::kEquidistant;
    } else if (dist_model == "none") {
      if (!AllZeroFrom(coeffs, 0))
        Fail(path, ck + ".distortion_coeffs", "distortion_model is none but the coefficients are not all zero");
      coeffs.clear();
    } else {
      Fail(path, ck + ".distortion_model",
           "unsupported distortion model '" + Excerpt(dist_model) + "' (expected radtan, equidistant or none)");
    }
    const YAML::Node res = field("resolution");
    if (!res.IsSequence() || res.size() != 2) Fail(path, ck + ".resolution", "expected [width, height]");
    const int w = YamlInt(path, ck + ".resolution[0]", res[0], 0);
    const int h = YamlInt(path, ck + ".resolution[1]", res[1], 0);
    Eigen::Matrix3d K;
    K << intr[0], 0, intr[2], 0, intr[1], intr[3], 0, 0, 1;
    CameraModel camera = MakeCamera(path, ck + ".intrinsics", model, K, coeffs, w, h);
    camera.name = ck;
    calib.cameras.push_back(std::move(camera));

    if (i > 0) {
      if (YamlHas(cam, "T_cn_cnm1")) {
        calib.cam_from_prev.push_back(ReadTransform(path, ck + ".T_cn_cnm1", cam["T_cn_cnm1"]));
        ++with_transform;
      } else if (first_without.empty()) {
        first_without = ck;
      }
    }
  }
  if (with_transform > 0 && !first_without.empty())
    Fail(path, first_without + ".T_cn_cnm1", "missing (other cameras have one)");
  return calib;
}

std::string WriteKalibr(const Calibration& calib, const std::string& path) {
  if (calib.cameras.empty()) Fail(path, "", "a Kalibr camchain needs at least one camera");
  if (calib.rectification)
    Fail(path, "rectification", "a Kalibr camchain cannot hold a stereo rectification (R1 R2 P1 P2 Q)");
  CheckChain(path, calib);
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (std::size_t i = 0; i < calib.cameras.size(); ++i) {
    const CameraModel& cam = calib.cameras[i];
    const std::string ck = "cam" + std::to_string(i);
    std::vector<double> d = cam.dist();
    const char* dist_model = "none";
    switch (cam.model()) {
      case ModelId::kPinhole: break;
      case ModelId::kPlumbBob:
        if (d[4] != 0)
          Fail(path, ck,
               "plumb_bob with k3 = " + FormatDouble(d[4]) +
                   " cannot be written: Kalibr's radtan has no k3 (use the ROS or OpenCV format)");
        d.resize(4);
        dist_model = "radtan";
        break;
      case ModelId::kRationalPolynomial:
        Fail(path, ck,
             "rational_polynomial cannot be written: Kalibr's radtan has no k3..k6 (use the ROS or OpenCV format)");
      case ModelId::kEquidistant: dist_model = "equidistant"; break;
    }
    out << YAML::Key << ck << YAML::Value << YAML::BeginMap;
    if (i > 0 && !calib.cam_from_prev.empty()) {
      const Eigen::Matrix4d T = calib.cam_from_prev[i - 1].Matrix();
      out << YAML::Key << "T_cn_cnm1" << YAML::Value << YAML::BeginSeq;
      for (int r = 0; r < 4; ++r) {
        const double row[4] = {T(r, 0), T(r, 1), T(r, 2), T(r, 3)};
        EmitDoubleList(out, row, 4);
      }
      out << YAML::EndSeq;
    }
    out << YAML::Key << "camera_model" << YAML::Value << "pinhole";
    out << YAML::Key << "distortion_coeffs" << YAML::Value;
    EmitDoubleList(out, d.data(), d.size());
    out << YAML::Key << "distortion_model" << YAML::Value << dist_model;
    const double intr[4] = {cam.fx(), cam.fy(), cam.cx(), cam.cy()};
    out << YAML::Key << "intrinsics" << YAML::Value;
    EmitDoubleList(out, intr, 4);
    out << YAML::Key << "resolution" << YAML::Value << YAML::Flow << YAML::BeginSeq << std::to_string(cam.width())
        << std::to_string(cam.height()) << YAML::EndSeq;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return EmitterText(path, out);
}

}  // namespace io_internal
}  // namespace stereorig
