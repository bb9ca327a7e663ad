#pragma once
// Private to the calibration-file I/O (io*.cpp): format detection and the per-format readers/writers
// (io_ros.cpp, io_opencv.cpp, io_kalibr.cpp); the helpers they share are in io_common.h. Nothing here is
// installed; yaml-cpp stays out of the public headers.
//
// Every reader takes the whole file text (already size-checked by ReadCalibrationText) and returns a
// Calibration or throws FormatError("<path>: <key>: <problem>"). Every writer returns the file text.
#include <yaml-cpp/yaml.h>

#include <string>

#include "io_common.h"
#include "stereorig/camera/io.h"

namespace stereorig {
namespace io_internal {

// Sniffs the text (see DetectCalibrationFormat in io.h); FormatError when nothing matches. When the
// sniffing parsed the text as YAML (ROS, Kalibr), the root is left in *yaml for the loader.
CalibrationFormat SniffFormat(const std::string& path, const std::string& text, YAML::Node* yaml = nullptr);

// `root` is the parsed top-level mapping (ParseYaml).
Calibration LoadRos(const std::string& path, const YAML::Node& root);
std::string WriteRos(const Calibration& calib, const std::string& path);

// OpenCV files are *written* with cv::FileStorage but *read* by our own bounded readers (yaml-cpp for
// YAML/JSON, an iterative XML parser; io_tree.h), never by cv::FileStorage: OpenCV 4.6's parsers crash
// (truncated XML attribute) and hang (mangled YAML) on malformed input, which no pre-check can rule out.
Calibration LoadOpenCV(const std::string& path, const std::string& text);
enum class CvTextFormat { kYaml, kXml, kJson };
std::string WriteOpenCV(const Calibration& calib, const std::string& path, CvTextFormat format);

Calibration LoadKalibr(const std::string& path, const YAML::Node& root);
std::string WriteKalibr(const Calibration& calib, const std::string& path);

}  // namespace io_internal
}  // namespace stereorig
