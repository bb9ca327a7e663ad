// The depth-camera calibration folder: ir.yaml + color.yaml (ROS camera_info, through camera/io.h) and depth.yaml
// (the rest), written and read with the calibration-file helpers of camera/ (depth_calibration.h).
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "../../camera/io_common.h"
#include "stereorig/camera/io.h"
#include "stereorig/core/error.h"
#include "stereorig/depth/depth_calibration.h"

namespace stereorig {
namespace {

namespace fs = std::filesystem;
using io_internal::Fail;

constexpr const char* kDepthFile = "depth.yaml";
constexpr const char* kIrFile = "ir.yaml";
constexpr const char* kColorFile = "color.yaml";
constexpr int kVersion = 1;

// {rows, cols, data} like ROS camera_info matrices.
void EmitMatrix(YAML::Emitter& out, const char* key, const double* v, int rows, int cols) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rows" << YAML::Value << rows << YAML::Key << "cols" << YAML::Value << cols;
  out << YAML::Key << "data" << YAML::Value;
  io_internal::EmitDoubleList(out, v, static_cast<std::size_t>(rows * cols));
  out << YAML::EndMap;
}

std::vector<double> ReadMatrix(const std::string& path, const std::string& key, const YAML::Node& n, int rows,
                               int cols) {
  if (!n.IsDefined() || !n.IsMap()) Fail(path, key, "expected a mapping with rows, cols and data");
  const int r = io_internal::YamlInt(path, key + ".rows", n["rows"], 1);
  const int c = io_internal::YamlInt(path, key + ".cols", n["cols"], 1);
  if (r != rows || c != cols)
    Fail(path, key,
         "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " + std::to_string(r) + "x" +
             std::to_string(c));
  std::vector<double> v = io_internal::YamlDoubleList(path, key + ".data", n["data"]);
  if (v.size() != static_cast<std::size_t>(rows * cols))
    Fail(path, key + ".data", "expected " + std::to_string(rows * cols) + " values, got " + std::to_string(v.size()));
  return v;
}

// A camera file name from depth.yaml: a plain file name beside it (no directories, so a file cannot point
// anywhere else on the disk).
std::string CameraFile(const std::string& path, const YAML::Node& root, const char* key) {
  if (!io_internal::YamlHas(root, key)) Fail(path, key, "missing (the camera_info file name beside depth.yaml)");
  const std::string name = io_internal::YamlString(path, key, root[key]);
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
    Fail(path, key, "expected a file name in the same folder, got '" + io_internal::Excerpt(name) + "'");
  return name;
}

}  // namespace

void SaveDepthCalibration(const DepthCameraCalibration& c, const std::string& dir) {
  Require(!dir.empty(), "dir", "a folder path");
  Require(c.depth_offset.allFinite(), "depth_offset", "finite (dx, dy) pixels");
  Require(std::isfinite(c.correction.a) && std::isfinite(c.correction.b) && std::isfinite(c.correction.c), "correction",
          "finite coefficients");
  Require(c.color_from_depth.R.allFinite() && c.color_from_depth.t.allFinite(), "color_from_depth", "a finite pose");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) Fail(dir, "", "cannot create the calibration folder" + (ec ? ": " + ec.message() : ""));
  const fs::path base(dir);
  SaveCamera(c.ir, (base / kIrFile).string(), CalibrationFormat::kRos);
  SaveCamera(c.color, (base / kColorFile).string(), CalibrationFormat::kRos);

  YAML::Emitter out;
  out << YAML::Comment("stereorig depth-camera calibration; the cameras are ROS camera_info files beside it");
  out << YAML::Newline;
  out << YAML::Comment("depth_offset [dx, dy] px: depth pixel (u, v) lies on the ray of IR pixel (u - dx, v - dy)");
  out << YAML::Newline << YAML::BeginMap;
  out << YAML::Key << "stereorig_depth_calibration" << YAML::Value << kVersion;
  out << YAML::Key << "ir_camera" << YAML::Value << kIrFile;
  out << YAML::Key << "color_camera" << YAML::Value << kColorFile;
  out << YAML::Key << "color_from_depth" << YAML::Value << YAML::BeginMap;
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = c.color_from_depth.R;
  EmitMatrix(out, "rotation", R.data(), 3, 3);
  EmitMatrix(out, "translation", c.color_from_depth.t.data(), 3, 1);
  out << YAML::EndMap;
  out << YAML::Key << "depth_offset" << YAML::Value;
  io_internal::EmitDoubleList(out, c.depth_offset.data(), 2);
  out << YAML::Key << "depth_correction" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << "z_true = a + b z + c z^2 (metres)";
  const double abc[3] = {c.correction.a, c.correction.b, c.correction.c};
  out << YAML::Key << "coefficients" << YAML::Value;
  io_internal::EmitDoubleList(out, abc, 3);
  out << YAML::EndMap;
  out << YAML::EndMap;
  const std::string path = (base / kDepthFile).string();
  io_internal::WriteCalibrationText(path, io_internal::EmitterText(path, out) + "\n");
}

DepthCameraCalibration LoadDepthCalibration(const std::string& path_in) {
  Require(!path_in.empty(), "path", "a calibration folder or its depth.yaml");
  std::error_code ec;
  const fs::path p(path_in);
  const fs::path file = fs::is_directory(p, ec) ? p / kDepthFile : p;
  const std::string path = file.string();
  const YAML::Node root = io_internal::ParseYaml(path, io_internal::ReadCalibrationText(path));
  if (!io_internal::YamlHas(root, "stereorig_depth_calibration"))
    Fail(path, "stereorig_depth_calibration", "missing: not a stereorig depth-camera calibration");
  const int version = io_internal::YamlInt(path, "stereorig_depth_calibration", root["stereorig_depth_calibration"], 1);
  if (version != kVersion)
    Fail(path, "stereorig_depth_calibration",
         "version " + std::to_string(version) + " is not supported (expected " + std::to_string(kVersion) + ")");
  const fs::path dir = file.parent_path();
  DepthCameraCalibration c;
  c.ir = LoadCamera((dir / CameraFile(path, root, "ir_camera")).string());
  c.color = LoadCamera((dir / CameraFile(path, root, "color_camera")).string());

  const YAML::Node pose = root["color_from_depth"];
  if (!pose.IsDefined() || !pose.IsMap())
    Fail(path, "color_from_depth", "expected a mapping with rotation, translation");
  const std::vector<double> R = ReadMatrix(path, "color_from_depth.rotation", pose["rotation"], 3, 3);
  const std::vector<double> t = ReadMatrix(path, "color_from_depth.translation", pose["translation"], 3, 1);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) c.color_from_depth.R(i, j) = R[static_cast<std::size_t>(3 * i + j)];
    c.color_from_depth.t(i) = t[static_cast<std::size_t>(i)];
  }
  io_internal::CheckRotation(path, "color_from_depth.rotation", c.color_from_depth.R);

  if (io_internal::YamlHas(root, "depth_offset")) {
    const std::vector<double> d = io_internal::YamlDoubleList(path, "depth_offset", root["depth_offset"]);
    if (d.size() != 2) Fail(path, "depth_offset", "expected [dx, dy], got " + std::to_string(d.size()) + " values");
    c.depth_offset = Eigen::Vector2d(d[0], d[1]);
  }
  if (io_internal::YamlHas(root, "depth_correction")) {
    const YAML::Node corr = root["depth_correction"];
    if (!corr.IsMap()) Fail(path, "depth_correction", "expected a mapping with coefficients [a, b, c]");
    const std::vector<double> abc =
        io_internal::YamlDoubleList(path, "depth_correction.coefficients", corr["coefficients"]);
    if (abc.size() != 3)
      Fail(path, "depth_correction.coefficients", "expected [a, b, c], got " + std::to_string(abc.size()) + " values");
    c.correction = DepthCorrection{abc[0], abc[1], abc[2]};
  }
  return c;
}

}  // namespace stereorig
