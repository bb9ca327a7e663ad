// Calibration files: the public API of stereorig/camera/io.h, format detection and the Load/Save
// dispatch. The formats live in io_ros.cpp, io_opencv.cpp and io_kalibr.cpp; the helpers they share
// (guards, numbers, checks, YAML accessors) in the files io_common.h lists.
#include "stereorig/camera/io.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <filesystem>
#include <new>
#include <opencv2/core.hpp>
#include <string>

#include "io_formats.h"

namespace stereorig {
namespace io_internal {

// ---- detection --------------------------------------------------------------------------------------

namespace {
// A top-level value that is an OpenCV matrix: {rows, cols, dt, data} or tagged !!opencv-matrix / type_id.
bool LooksLikeOpenCVMatrix(const YAML::Node& v) {
  if (!v.IsDefined() || !v.IsMap()) return false;
  return YamlHas(v, "dt") || YamlHas(v, "type_id") || v.Tag().find("opencv-matrix") != std::string::npos;
}
}  // namespace

CalibrationFormat SniffFormat(const std::string& path, const std::string& text, YAML::Node* yaml) {
  const std::size_t p = text.find_first_not_of(" \t\r\n");
  if (p == std::string::npos) Fail(path, "", "empty file");
  if (text.compare(p, 6, "%YAML:") == 0 || text.compare(p, 5, "<?xml") == 0 ||
      text.compare(p, 15, "<opencv_storage") == 0)
    return CalibrationFormat::kOpenCV;
  const bool mentions_opencv_matrix = text.find("opencv-matrix") != std::string::npos;
  if (text[p] == '{' && mentions_opencv_matrix) return CalibrationFormat::kOpenCV;  // FileStorage JSON
  YAML::Node root;
  try {
    root = ParseYaml(path, text);
  } catch (const FormatError&) {
    if (mentions_opencv_matrix) return CalibrationFormat::kOpenCV;  // OpenCV YAML without the %YAML:1.0 line
    throw;
  }
  if (YamlHas(root, "cam0")) {
    if (yaml) *yaml = root;
    return CalibrationFormat::kKalibr;
  }
  for (auto it = root.begin(); it != root.end(); ++it)
    if (LooksLikeOpenCVMatrix(it->second)) return CalibrationFormat::kOpenCV;
  for (const char* key : {"camera_matrix", "distortion_model", "distortion_coefficients", "rectification_matrix",
                          "projection_matrix", "camera_name"})
    if (YamlHas(root, key)) {
      if (yaml) *yaml = root;
      return CalibrationFormat::kRos;
    }
  Fail(path, "",
       "unrecognized calibration file: expected ROS camera_info (camera_matrix with rows/cols/data), a Kalibr "
       "camchain (cam0: ...) or OpenCV FileStorage (%YAML:1.0 or XML)");
}

}  // namespace io_internal

// ---- public API -----------------------------------------------------------------------------------------

namespace {

using namespace io_internal;

// Runs f, turning everything that is not already a FormatError into one that names the file.
template <typename F>
auto Guarded(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const FormatError&) {
    throw;
  } catch (const DeviceError&) {
    throw;  // a file-system fault (missing folder, full disk) stays an OSError in Python, as for every writer
  } catch (const YAML::Exception& e) {
    Fail(path, "", std::string("YAML error: ") + e.what());
  } catch (const cv::Exception& e) {
    if (e.code == cv::Error::StsNoMem) throw;  // out of memory is a MemoryError, not a fault of the file
    Fail(path, "", "OpenCV FileStorage error: " + e.err);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    Fail(path, "", e.what());
  } catch (...) {
    Fail(path, "", "unknown error");
  }
}

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

CalibrationFormat ParseCalibrationFormat(const std::string& name, const char* argument) {
  std::string l = name;
  std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return std::tolower(c); });
  if (l == "auto") return CalibrationFormat::kAuto;
  if (l == "ros") return CalibrationFormat::kRos;
  if (l == "opencv") return CalibrationFormat::kOpenCV;
  if (l == "kalibr") return CalibrationFormat::kKalibr;
  throw InvalidArgument(std::string(argument) + ": unknown calibration format '" + name +
                        "', expected one of auto, ros, opencv, kalibr");
}

const char* CalibrationFormatName(CalibrationFormat format) {
  switch (format) {
    case CalibrationFormat::kAuto: return "auto";
    case CalibrationFormat::kRos: return "ros";
    case CalibrationFormat::kOpenCV: return "opencv";
    case CalibrationFormat::kKalibr: return "kalibr";
  }
  return "unknown";
}

CalibrationFormat DetectCalibrationFormat(const std::string& path) {
  return Guarded(path, [&] { return SniffFormat(path, ReadCalibrationText(path)); });
}

Calibration LoadCalibration(const std::string& path) {
  return Guarded(path, [&] {
    const std::string text = ReadCalibrationText(path);
    YAML::Node root;
    const CalibrationFormat format = SniffFormat(path, text, &root);
    Calibration calib;
    switch (format) {
      case CalibrationFormat::kRos: calib = LoadRos(path, root); break;
      case CalibrationFormat::kOpenCV: calib = LoadOpenCV(path, text); break;
      case CalibrationFormat::kKalibr: calib = LoadKalibr(path, root); break;
      case CalibrationFormat::kAuto: Fail(path, "", "unrecognized calibration file");
    }
    calib.format = format;
    return calib;
  });
}

CameraModel LoadCamera(const std::string& path, int index) {
  Calibration calib = LoadCalibration(path);
  const int n = static_cast<int>(calib.cameras.size());
  if (index < 0 || index >= n)
    Fail(path, "",
         "no camera " + std::to_string(index) + " (the file holds " + std::to_string(n) +
             (n == 1 ? " camera)" : " cameras)"));
  return calib.cameras[static_cast<std::size_t>(index)];
}

void SaveCalibration(const Calibration& calib, const std::string& path, CalibrationFormat format) {
  Guarded(path, [&] {
    const std::string ext = LowerExtension(path);
    CalibrationFormat f = format;
    if (f == CalibrationFormat::kAuto) {
      const std::size_t n = calib.cameras.size();
      if (ext == ".xml" || ext == ".json")
        f = CalibrationFormat::kOpenCV;
      else if (n == 1)
        f = CalibrationFormat::kRos;
      else if (n <= 2)
        f = CalibrationFormat::kOpenCV;
      else
        f = CalibrationFormat::kKalibr;
    }
    std::string text;
    switch (f) {
      case CalibrationFormat::kRos: text = WriteRos(calib, path); break;
      case CalibrationFormat::kOpenCV:
        text = WriteOpenCV(calib, path,
                           ext == ".xml"    ? CvTextFormat::kXml
                           : ext == ".json" ? CvTextFormat::kJson
                                            : CvTextFormat::kYaml);
        break;
      case CalibrationFormat::kKalibr: text = WriteKalibr(calib, path); break;
      default: Fail(path, "", "unknown calibration format");
    }
    WriteCalibrationText(path, text);
  });
}

void SaveCamera(const CameraModel& camera, const std::string& path, CalibrationFormat format) {
  Calibration calib;
  calib.cameras.push_back(camera);
  SaveCalibration(calib, path, format);
}

}  // namespace stereorig
