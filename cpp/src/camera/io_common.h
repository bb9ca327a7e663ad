#pragma once
// Private to the calibration-file I/O (io*.cpp): the helpers every format shares. Nothing here is
// installed; yaml-cpp stays out of the public headers.
//
//   io_files.cpp    Fail, reading / writing the file text with its guards
//   io_nesting.cpp  CheckYamlNesting, the pre-parse scan that bounds yaml-cpp's recursion
//   io_numbers.cpp  number formatting / parsing, Excerpt
//   io_checks.cpp   camera construction and geometry checks
//   io_yaml.cpp     yaml-cpp parsing, typed accessors and emitting
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "stereorig/camera/io.h"
#include "stereorig/core/error.h"

namespace stereorig {
namespace io_internal {

// Files larger than this are refused before any parser sees them.
constexpr std::size_t kMaxFileBytes = std::size_t{16} << 20;
// Deepest nesting (block + flow levels, or XML elements) accepted. Real calibration files nest 3 or 4
// levels; yaml-cpp recurses once per level.
constexpr int kMaxNesting = 64;
// yaml-cpp needs ~450 bytes per node: texts estimated to hold more nodes than this are refused (a
// calibration file has a few hundred; calibration.cpp's per-view point lists some ten thousand).
constexpr std::size_t kMaxYamlNodes = 1000000;

// ---- errors and files (io_files.cpp) ----------------------------------------------------------------
// Throws FormatError("<path>: <key>: <problem>"), or "<path>: <problem>" when key is empty.
[[noreturn]] void Fail(const std::string& path, const std::string& key, const std::string& problem);

// The file's bytes: FormatError if it cannot be opened, is a directory, is empty (only white space), is
// larger than kMaxFileBytes or holds NUL bytes (not a text file).
std::string ReadCalibrationText(const std::string& path);
void WriteCalibrationText(const std::string& path, const std::string& text);

// ---- nesting guard (io_nesting.cpp) -----------------------------------------------------------------
// Conservative pre-parse scan of YAML (and JSON): FormatError when the structure nests deeper than
// kMaxNesting or holds more than about kMaxYamlNodes nodes.
void CheckYamlNesting(const std::string& path, const std::string& text);

// ---- numbers (io_numbers.cpp) -----------------------------------------------------------------------
// 17 significant digits (exact round trip), locale independent, always with a '.' so that PyYAML and
// other YAML 1.1 readers see a float ("1.0", "1.0e+20").
std::string FormatDouble(double v);
// Locale-independent, whole-string parses. ParseDouble accepts YAML's .inf/.nan spellings (the value is
// then not finite: callers reject it with a clear message).
bool ParseDouble(const std::string& s, double* v);
bool ParseInt(const std::string& s, long long* v);
// A short, printable excerpt of a scalar for error messages.
std::string Excerpt(const std::string& s);

// ---- camera / geometry checks (io_checks.cpp) -------------------------------------------------------
// Checks K has the [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] form with positive focal lengths, then builds
// the camera; all problems are FormatErrors naming `key`.
CameraModel MakeCamera(const std::string& path, const std::string& key, ModelId model, const Eigen::Matrix3d& K,
                       const std::vector<double>& dist, int width, int height);
// FormatError unless R is a proper rotation (orthonormal within 1e-3, det > 0).
void CheckRotation(const std::string& path, const std::string& key, const Eigen::Matrix3d& R);
// True when the distortion coefficients from index `from` on are all zero.
bool AllZeroFrom(const std::vector<double>& d, std::size_t from);
// cam_from_prev must be empty or hold cameras - 1 transforms (any count when there is no camera).
void CheckChain(const std::string& path, const Calibration& calib);

// ---- YAML (yaml-cpp) helpers used by the ROS and Kalibr formats and by format detection (io_yaml.cpp) -
// Guards (CheckYamlNesting), parses and checks the top level is a mapping.
YAML::Node ParseYaml(const std::string& path, const std::string& text);
// True when the key is present with a non-null value.
bool YamlHas(const YAML::Node& map, const char* key);
double YamlDouble(const std::string& path, const std::string& key, const YAML::Node& n);
int YamlInt(const std::string& path, const std::string& key, const YAML::Node& n, int min_value);
std::string YamlString(const std::string& path, const std::string& key, const YAML::Node& n);
std::vector<double> YamlDoubleList(const std::string& path, const std::string& key, const YAML::Node& n);
// Emits a flow list of doubles, each with FormatDouble.
void EmitDoubleList(YAML::Emitter& out, const double* v, std::size_t n);
// yaml-cpp's text, or FormatError if the emitter failed.
std::string EmitterText(const std::string& path, const YAML::Emitter& out);

}  // namespace io_internal
}  // namespace stereorig
