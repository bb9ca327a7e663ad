#pragma once
// Calibration files: ROS camera_info YAML, OpenCV FileStorage (YAML/XML/JSON, as OpenCV's calibration.cpp and
// stereo_calib.cpp samples write them) and Kalibr camchain YAML. Doubles are written with 17 significant
// digits, so a save/load round trip is exact. Every failure is a FormatError naming file, key and problem
// ("camera.yaml: camera_matrix: expected 9 values (rows 3, cols 3), got 6"); nothing else escapes, and no
// input crashes or hangs a loader: files over 16 MiB or nested deeper than 64 levels are refused before
// parsing, and OpenCV files are read by our own bounded readers (cv::FileStorage only writes them).
// Per-format details (which keys are required, how pinhole is written, ...) are in src/camera/io_*.cpp.
#include <optional>
#include <string>
#include <vector>

#include "stereorig/camera/camera_model.h"
#include "stereorig/camera/rigid3.h"

namespace stereorig {

enum class CalibrationFormat { kAuto, kRos, kOpenCV, kKalibr };

// "ros", "opencv", "kalibr" (and "auto"); throws InvalidArgument naming `argument` otherwise.
CalibrationFormat ParseCalibrationFormat(const std::string& name, const char* argument = "format");
const char* CalibrationFormatName(CalibrationFormat format);

// OpenCV stereo_calib.cpp's extrinsics.yml rectification part (R1 R2 P1 P2 Q).
struct StereoRectification {
  Eigen::Matrix3d R1, R2;
  Matrix34d P1, P2;
  Eigen::Matrix4d Q;
  bool operator==(const StereoRectification& o) const {
    return R1 == o.R1 && R2 == o.R2 && P1 == o.P1 && P2 == o.P2 && Q == o.Q;
  }
};

// Everything a calibration file can hold.
struct Calibration {
  std::vector<CameraModel> cameras;
  // cam_from_prev[k] maps points of camera k to camera k + 1 (Kalibr's T_cn_cnm1 of cam k+1; for a stereo
  // pair cam_from_prev[0] is right_from_left, OpenCV's R and T). An OpenCV extrinsics.yml has one of these
  // and no cameras.
  std::vector<Rigid3d> cam_from_prev;
  std::optional<StereoRectification> rectification;
  // What the file was read as (kAuto for a Calibration built in code).
  CalibrationFormat format = CalibrationFormat::kAuto;
};

// Sniffs the format from the content: "%YAML:1.0" / "<?xml" / "<opencv_storage>" / a top-level value that
// is an OpenCV matrix (dt, !!opencv-matrix, "type_id") -> OpenCV, a top-level "cam0:" -> Kalibr,
// "camera_matrix:" (or another camera_info key) -> ROS. FormatError when nothing matches.
CalibrationFormat DetectCalibrationFormat(const std::string& path);

Calibration LoadCalibration(const std::string& path);
// The camera at `index` of the file (0 = first / left). Throws FormatError if the file has no such camera.
CameraModel LoadCamera(const std::string& path, int index = 0);

// Writes `calib` in `format` (kAuto: .xml / .json -> OpenCV XML / JSON; otherwise ROS for one camera,
// OpenCV YAML for a stereo pair or extrinsics alone, Kalibr for three or more cameras; an explicit kOpenCV
// also picks XML / JSON / YAML by extension). Throws FormatError when the format cannot hold it (e.g.
// Kalibr and k3 != 0, ROS and several cameras, a model the format lacks).
void SaveCalibration(const Calibration& calib, const std::string& path,
                     CalibrationFormat format = CalibrationFormat::kAuto);
void SaveCamera(const CameraModel& camera, const std::string& path,
                CalibrationFormat format = CalibrationFormat::kAuto);

}  // namespace stereorig
