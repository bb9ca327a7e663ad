// ROS camera_info YAML, as camera_calibration_parsers reads and writes it:
//
//   image_width: 640
//   image_height: 480
//   camera_name: left
//   camera_matrix: {rows: 3, cols: 3, data: [...]}          (block mapping, flow data list)
//   distortion_model: plumb_bob | rational_polynomial | equidistant
//   distortion_coefficients: {rows: 1, cols: N, data: [...]}
//   rectification_matrix: {rows: 3, cols: 3, data: [...]}
//   projection_matrix: {rows: 3, cols: 4, data: [...]}
//
// Reading: image_width, image_height, camera_matrix and distortion_coefficients are required (as ROS's
// parser requires them); camera_name, distortion_model (default plumb_bob, as ROS), rectification_matrix
// and projection_matrix are optional. "fisheye" is an alias of equidistant; "pinhole", or plumb_bob / an
// empty model with no coefficients, is our pinhole model; plumb_bob with 1 to 4 coefficients is padded
// with zeros. The projection is set on the camera only when the file has one that differs from the
// default [K | 0], so cameras without a projection round-trip exactly.
// Writing: pinhole is written the way ROS writes an uncalibrated camera_info: distortion_model plumb_bob
// with an empty coefficient list (image_geometry treats it as no distortion); it loads back as pinhole.
// P is always written (ROS requires it): the camera's projection, or [K | 0] when it has none.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "io_formats.h"

namespace stereorig {
namespace io_internal {
namespace {

struct RosMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<double> data;  // row-major
};

RosMatrix ReadRosMatrix(const std::string& path, const std::string& key, const YAML::Node& n) {
  if (!n.IsMap()) Fail(path, key, "expected a mapping with rows, cols and data");
  for (const char* field : {"rows", "cols", "data"})
    if (!YamlHas(n, field)) Fail(path, key, std::string("missing '") + field + "'");
  RosMatrix m;
  m.rows = YamlInt(path, key + ".rows", n["rows"], 0);
  m.cols = YamlInt(path, key + ".cols", n["cols"], 0);
  const YAML::Node data = n["data"];
  if (!data.IsSequence()) Fail(path, key + ".data", "expected a list of numbers");
  const long long expected = static_cast<long long>(m.rows) * m.cols;
  if (static_cast<long long>(data.size()) != expected)
    Fail(path, key,
         "expected " + std::to_string(expected) + " values (rows " + std::to_string(m.rows) + ", cols " +
             std::to_string(m.cols) + "), got " + std::to_string(data.size()));
  m.data = YamlDoubleList(path, key + ".data", data);
  return m;
}

void ExpectShape(const std::string& path, const std::string& key, const RosMatrix& m, int rows, int cols) {
  if (m.rows != rows || m.cols != cols)
    Fail(path, key,
         "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " + std::to_string(m.rows) +
             "x" + std::to_string(m.cols));
}

template <int R, int C>
Eigen::Matrix<double, R, C> ToEigen(const RosMatrix& m) {
  Eigen::Matrix<double, R, C> out;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) out(r, c) = m.data[static_cast<std::size_t>(r * C + c)];
  return out;
}

template <typename Derived>
void EmitRosMatrix(YAML::Emitter& out, const char* key, const Eigen::MatrixBase<Derived>& m) {
  std::vector<double> row_major;
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) row_major.push_back(m(r, c));
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rows" << YAML::Value << std::to_string(m.rows());
  out << YAML::Key << "cols" << YAML::Value << std::to_string(m.cols());
  out << YAML::Key << "data" << YAML::Value;
  EmitDoubleList(out, row_major.data(), row_major.size());
  out << YAML::EndMap;
}

}  // namespace

Calibration LoadRos(const std::string& path, const YAML::Node& root) {
  auto required = [&](const char* key) {
    if (!YamlHas(root, key)) Fail(path, key, "missing (required in a ROS camera_info file)");
    return root[key];
  };
  const int width = YamlInt(path, "image_width", required("image_width"), 0);
  const int height = YamlInt(path, "image_height", required("image_height"), 0);
  const std::string name = YamlHas(root, "camera_name") ? YamlString(path, "camera_name", root["camera_name"]) : "";

  const RosMatrix K = ReadRosMatrix(path, "camera_matrix", required("camera_matrix"));
  ExpectShape(path, "camera_matrix", K, 3, 3);

  const std::string model_name =
      YamlHas(root, "distortion_model") ? YamlString(path, "distortion_model", root["distortion_model"]) : "";
  const RosMatrix D = ReadRosMatrix(path, "distortion_coefficients", required("distortion_coefficients"));
  if (D.rows != 1 && D.cols != 1 && !D.data.empty())
    Fail(path, "distortion_coefficients",
         "expected a 1xN vector, got " + std::to_string(D.rows) + "x" + std::to_string(D.cols));
  std::vector<double> d = D.data;
  const std::string count = std::to_string(d.size());
  ModelId model = ModelId::kPinhole;
  if (model_name.empty() || model_name == "plumb_bob") {
    // ROS's parser assumes plumb_bob when the model is missing.
    if (d.size() > 5)
      Fail(path, "distortion_coefficients", "plumb_bob takes at most 5 coefficients (k1 k2 p1 p2 k3), got " + count);
    if (!d.empty()) {
      model = ModelId::kPlumbBob;
      d.resize(5, 0.0);
    }
  } else if (model_name == "rational_polynomial") {
    if (d.size() != 8)
      Fail(path, "distortion_coefficients",
           "rational_polynomial takes 8 coefficients (k1 k2 p1 p2 k3 k4 k5 k6), got " + count);
    model = ModelId::kRationalPolynomial;
  } else if (model_name == "equidistant" || model_name == "fisheye") {
    if (d.size() != 4)
      Fail(path, "distortion_coefficients", model_name + " takes 4 coefficients (k1 k2 k3 k4), got " + count);
    model = ModelId::kEquidistant;
  } else if (model_name == "pinhole") {
    if (!AllZeroFrom(d, 0))
      Fail(path, "distortion_coefficients", "distortion_model is pinhole but the coefficients are not all zero");
    d.clear();
  } else {
    Fail(path, "distortion_model",
         "unknown distortion model '" + Excerpt(model_name) +
             "' (expected plumb_bob, rational_polynomial, equidistant (alias fisheye) or pinhole)");
  }

  CameraModel camera = MakeCamera(path, "camera_matrix", model, ToEigen<3, 3>(K), d, width, height);
  camera.name = name;
  if (YamlHas(root, "rectification_matrix")) {
    const RosMatrix R = ReadRosMatrix(path, "rectification_matrix", root["rectification_matrix"]);
    ExpectShape(path, "rectification_matrix", R, 3, 3);
    if (!IsRotation(ToEigen<3, 3>(R))) Fail(path, "rectification_matrix", "not a rotation (R^T R = I, det R = +1)");
    camera.set_rectification(ToEigen<3, 3>(R));
  }
  if (YamlHas(root, "projection_matrix")) {
    const RosMatrix P = ReadRosMatrix(path, "projection_matrix", root["projection_matrix"]);
    ExpectShape(path, "projection_matrix", P, 3, 4);
    const Matrix34d Pm = ToEigen<3, 4>(P);
    if (Pm != camera.projection()) camera.set_projection(Pm);
  }
  Calibration calib;
  calib.cameras.push_back(std::move(camera));
  return calib;
}

std::string WriteRos(const Calibration& calib, const std::string& path) {
  if (calib.cameras.size() != 1)
    Fail(path, "",
         "a ROS camera_info file holds exactly one camera, got " + std::to_string(calib.cameras.size()) +
             " (save each camera with SaveCamera, or use the OpenCV or Kalibr format)");
  if (!calib.cam_from_prev.empty())
    Fail(path, "cam_from_prev", "a ROS camera_info file cannot hold camera extrinsics; use OpenCV or Kalibr");
  if (calib.rectification)
    Fail(path, "rectification",
         "a ROS camera_info file cannot hold a stereo rectification (R1 R2 P1 P2 Q); use the OpenCV format or "
         "each camera's rectification/projection");
  const CameraModel& cam = calib.cameras[0];
  const std::vector<double> dist = cam.dist();
  const Eigen::Matrix3d K = cam.K();
  const Matrix34d P = cam.projection();
  if (!cam.rectification().allFinite() || !P.allFinite()) Fail(path, "", "rectification/projection not finite");

  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << std::to_string(cam.width());
  out << YAML::Key << "image_height" << YAML::Value << std::to_string(cam.height());
  out << YAML::Key << "camera_name" << YAML::Value << cam.name;
  EmitRosMatrix(out, "camera_matrix", K);
  out << YAML::Key << "distortion_model" << YAML::Value
      << (cam.model() == ModelId::kPinhole ? "plumb_bob" : cam.model_name());
  out << YAML::Key << "distortion_coefficients" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rows" << YAML::Value << "1";
  out << YAML::Key << "cols" << YAML::Value << std::to_string(dist.size());
  out << YAML::Key << "data" << YAML::Value;
  EmitDoubleList(out, dist.data(), dist.size());
  out << YAML::EndMap;
  EmitRosMatrix(out, "rectification_matrix", cam.rectification());
  EmitRosMatrix(out, "projection_matrix", P);
  out << YAML::EndMap;
  return EmitterText(path, out);
}

}  // namespace io_internal
}  // namespace stereorig
