// Calibration files: the shared guards and helpers, format detection and the Load/Save dispatch.
// The formats themselves live in io_ros.cpp, io_opencv.cpp and io_kalibr.cpp.
#include "stereorig/camera/io.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/LU>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <new>
#include <opencv2/core.hpp>
#include <system_error>
#include <vector>

#include "io_formats.h"

namespace stereorig {
namespace io_internal {

void Fail(const std::string& path, const std::string& key, const std::string& problem) {
  std::string msg = path + ": ";
  if (!key.empty()) msg += key + ": ";
  throw FormatError(msg + problem);
}

// ---- files -----------------------------------------------------------------------------------------

std::string ReadCalibrationText(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) Fail(path, "", "cannot open: is a directory");
  std::ifstream f(path, std::ios::binary);
  if (!f) Fail(path, "", "cannot open file (missing or unreadable)");
  std::string text;
  char buf[1 << 16];
  while (f) {
    f.read(buf, sizeof buf);
    text.append(buf, static_cast<std::size_t>(f.gcount()));
    if (text.size() > kMaxFileBytes) Fail(path, "", "file is larger than 16 MiB; not a calibration file");
  }
  if (f.bad()) Fail(path, "", "read error");
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // UTF-8 byte order mark
  if (text.find('\0') != std::string::npos) Fail(path, "", "contains NUL bytes; not a text file");
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) Fail(path, "", "empty file");
  return text;
}

void WriteCalibrationText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) Fail(path, "", "cannot open file for writing");
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  f.close();
  if (!f) Fail(path, "", "write failed");
}

// ---- nesting guards -------------------------------------------------------------------------------

namespace {

[[noreturn]] void TooDeep(const std::string& path, int line) {
  Fail(path, "",
       "nesting deeper than " + std::to_string(kMaxNesting) + " levels" +
           (line > 0 ? " at line " + std::to_string(line) : std::string()) + "; refusing to parse");
}

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

}  // namespace

// A YAML-aware scan that over-estimates nesting: block levels from an indentation stack (each block level
// needs deeper indentation or a compact "- " / "? " indicator), flow levels from [ and {, skipping quoted
// scalars, comments and block scalars. It never has to be exact: yaml-cpp has its own (much deeper)
// recursion guard behind it; this one keeps the stack use small whatever the caller's thread.
void CheckYamlNesting(const std::string& path, const std::string& s) {
  const std::size_t n = s.size();
  std::vector<int> block;   // indentation columns of the open block levels
  int flow = 0;             // open [ and {
  char quote = 0;           // inside a '...' or "..." scalar
  int block_scalar = -1;    // >= 0: inside a | or > scalar whose header line had this indentation
  int line_indent = 0;
  int line = 1;
  bool line_start = true;
  bool prev_blank = true;   // the previous character was blank (or the line start)
  char last_sig = 0;        // last significant character outside quotes; 0 right after a line start
  char token_first = 0;     // first character of the current / most recent token
  int token_len = 0;
  std::size_t nodes = 0;    // over-estimate of the node count: lines, commas, indicators, openers
  auto count_node = [&] {
    if (++nodes > kMaxYamlNodes)
      Fail(path, "", "more than " + std::to_string(kMaxYamlNodes) + " values; not a calibration file");
  };
  std::size_t i = 0;
  while (i < n) {
    if (line_start) {
      line_start = false;
      std::size_t j = i;
      int indent = 0;
      while (j < n && (s[j] == ' ' || s[j] == '\t')) ++j, ++indent;
      const bool empty_line = j >= n || s[j] == '\n' || s[j] == '\r';
      if (block_scalar >= 0) {
        if (empty_line || indent > block_scalar) {  // content of the block scalar: skip the line
          while (j < n && s[j] != '\n') ++j;
          i = j;
          continue;
        }
        block_scalar = -1;
      }
      if (quote == 0 && flow == 0 && !empty_line && s[j] != '#') {
        line_indent = indent;
        while (!block.empty() && block.back() > indent) block.pop_back();
        if (block.empty() || block.back() < indent) block.push_back(indent);
        int col = indent;
        // Compact nested entries on one line: "- - - x", "- ? x", ": - x".
        while (j + 1 < n && (s[j] == '-' || s[j] == '?' || s[j] == ':') && (s[j + 1] == ' ' || s[j + 1] == '\t')) {
          ++j, ++col;
          while (j < n && (s[j] == ' ' || s[j] == '\t')) ++j, ++col;
          block.push_back(col);
          count_node();
          if (static_cast<int>(block.size()) > kMaxNesting) TooDeep(path, line);
        }
        if (static_cast<int>(block.size()) + flow > kMaxNesting) TooDeep(path, line);
        last_sig = 0;
        token_first = 0;
        token_len = 0;
      }
      prev_blank = true;
      i = j;
      continue;
    }
    const char c = s[i];
    if (c == '\n') {
      count_node();
      ++i, ++line;
      line_start = true;
      prev_blank = true;
      continue;
    }
    if (quote == '"') {
      if (c == '\\') {
        i += 2;  // an escape; an escaped line break only shifts the line count
        continue;
      }
      if (c == '"') quote = 0, last_sig = c, prev_blank = false;
      ++i;
      continue;
    }
    if (quote == '\'') {
      if (c == '\'') {
        if (i + 1 < n && s[i + 1] == '\'') {  // '' is an escaped quote
          i += 2;
          continue;
        }
        quote = 0, last_sig = c, prev_blank = false;
      }
      ++i;
      continue;
    }
    if (IsBlank(c)) {
      prev_blank = true;
      ++i;
      continue;
    }
    if (c == '#' && prev_blank) {  // comment to the end of the line
      while (i < n && s[i] != '\n') ++i;
      continue;
    }
    const bool after_flow_indicator = last_sig == '[' || last_sig == '{' || last_sig == ',';
    const bool token_start = prev_blank || after_flow_indicator || (flow > 0 && last_sig == ':');
    if (token_start && (c == '"' || c == '\'')) {
      const bool after_indicator = last_sig == 0 || after_flow_indicator ||
                                   (last_sig == ':' && (prev_blank || flow > 0)) ||
                                   ((last_sig == '-' || last_sig == '?') && token_len == 1 && prev_blank);
      const bool after_property = prev_blank && (token_first == '!' || token_first == '&');
      if (after_indicator || after_property) {
        quote = c;
        prev_blank = false;
        ++i;
        continue;
      }
    }
    if (token_start && flow == 0 && (c == '|' || c == '>') &&
        (last_sig == 0 || last_sig == ':' || ((last_sig == '-' || last_sig == '?') && token_len == 1))) {
      block_scalar = line_indent;  // the header's rest of line is indicators or a comment
      while (i < n && s[i] != '\n') ++i;
      continue;
    }
    if (c == ',' || c == ':') count_node();
    if ((c == '[' || c == '{') && (flow > 0 || token_start)) {
      count_node();
      ++flow;
      if (flow + static_cast<int>(block.size()) > kMaxNesting) TooDeep(path, line);
      token_first = c, token_len = 1;
    } else if ((c == ']' || c == '}') && flow > 0) {
      --flow;
      token_first = c, token_len = 1;
    } else if (flow > 0 && c == ',') {
      token_first = c, token_len = 1;
    } else if (token_start) {
      token_first = c, token_len = 1;
    } else {
      ++token_len;
    }
    last_sig = c;
    prev_blank = false;
    ++i;
  }
}

// ---- numbers ----------------------------------------------------------------------------------------

std::string FormatDouble(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEni") == std::string::npos) {
    s += ".0";
  } else if (s.find('.') == std::string::npos) {
    const std::size_t e = s.find_first_of("eE");
    if (e != std::string::npos) s.insert(e, ".0");
  }
  return s;
}

bool ParseDouble(const std::string& s, double* v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '-' || *b == '+')) return false;
  }
  std::string rest(b, e);
  std::transform(rest.begin(), rest.end(), rest.begin(), [](unsigned char c) { return std::tolower(c); });
  const bool negative = !rest.empty() && rest[0] == '-';
  const std::string body = negative ? rest.substr(1) : rest;
  if (body == ".inf") {
    *v = negative ? -HUGE_VAL : HUGE_VAL;
    return true;
  }
  if (body == ".nan") {
    *v = std::nan("");
    return true;
  }
  const auto r = std::from_chars(b, e, *v, std::chars_format::general);
  return b != e && r.ec == std::errc() && r.ptr == e;
}

bool ParseInt(const std::string& s, long long* v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '-' || *b == '+')) return false;
  }
  const auto r = std::from_chars(b, e, *v, 10);
  return b != e && r.ec == std::errc() && r.ptr == e;
}

std::string Excerpt(const std::string& s) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMax) out += "...";
  return out;
}

// ---- camera / geometry checks -----------------------------------------------------------------------

CameraModel MakeCamera(const std::string& path, const std::string& key, ModelId model, const Eigen::Matrix3d& K,
                       const std::vector<double>& dist, int width, int height) {
  if (!K.allFinite()) Fail(path, key, "values must be finite");
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    Fail(path, key, "expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  if (K(0, 1) != 0) Fail(path, key, "skew K[0][1] = " + FormatDouble(K(0, 1)) + " is not supported (must be 0)");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0))
    Fail(path, key,
         "focal lengths must be positive, got fx = " + FormatDouble(K(0, 0)) + ", fy = " + FormatDouble(K(1, 1)));
  for (double d : dist)
    if (!std::isfinite(d)) Fail(path, key, "distortion coefficients must be finite");
  try {
    return CameraModel::FromK(model, K, dist, width, height);
  } catch (const std::exception& e) {
    Fail(path, key, e.what());
  }
}

void CheckRotation(const std::string& path, const std::string& key, const Eigen::Matrix3d& R) {
  if (!R.allFinite()) Fail(path, key, "values must be finite");
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err <= 1e-3) || !(R.determinant() > 0))
    Fail(path, key, "not a rotation matrix (R^T R - I up to " + FormatDouble(err) + ", det " +
                        FormatDouble(R.determinant()) + ")");
}

bool AllZeroFrom(const std::vector<double>& d, std::size_t from) {
  for (std::size_t i = from; i < d.size(); ++i)
    if (d[i] != 0) return false;
  return true;
}

void CheckChain(const std::string& path, const Calibration& calib) {
  const std::size_t n = calib.cameras.size();
  if (n > 0 && !calib.cam_from_prev.empty() && calib.cam_from_prev.size() != n - 1)
    Fail(path, "cam_from_prev",
         "holds " + std::to_string(calib.cam_from_prev.size()) + " transforms for " + std::to_string(n) +
             " cameras (expected none or " + std::to_string(n - 1) + ")");
  for (std::size_t k = 0; k < calib.cam_from_prev.size(); ++k) {
    const Rigid3d& T = calib.cam_from_prev[k];
    if (!T.R.allFinite() || !T.t.allFinite())
      Fail(path, "cam_from_prev[" + std::to_string(k) + "]", "values must be finite");
  }
  if (calib.rectification) {
    const StereoRectification& r = *calib.rectification;
    if (!r.R1.allFinite() || !r.R2.allFinite() || !r.P1.allFinite() || !r.P2.allFinite() || !r.Q.allFinite())
      Fail(path, "rectification", "values must be finite");
  }
}

// ---- YAML helpers -------------------------------------------------------------------------------

YAML::Node ParseYaml(const std::string& path, const std::string& text) {
  CheckYamlNesting(path, text);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::string where;
    if (!e.mark.is_null())
      where = " at line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1);
    Fail(path, "", "YAML syntax error" + where + ": " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) Fail(path, "", "empty file (no YAML content)");
  if (!root.IsMap()) Fail(path, "", "top level is not a mapping");
  return root;
}

bool YamlHas(const YAML::Node& map, const char* key) {
  if (!map.IsDefined() || !map.IsMap()) return false;
  const YAML::Node v = map[key];
  return v.IsDefined() && !v.IsNull();
}

namespace {
const char* YamlKind(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "a scalar";
}
}  // namespace

double YamlDouble(const std::string& path, const std::string& key, const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) Fail(path, key, "expected a number, got nothing");
  if (!n.IsScalar()) Fail(path, key, std::string("expected a number, got ") + YamlKind(n));
  if (n.Tag() == "!") Fail(path, key, "expected a number, got the quoted string '" + Excerpt(n.Scalar()) + "'");
  double v = 0;
  if (!ParseDouble(n.Scalar(), &v)) Fail(path, key, "expected a number, got '" + Excerpt(n.Scalar()) + "'");
  if (!std::isfinite(v)) Fail(path, key, "value '" + Excerpt(n.Scalar()) + "' is not finite");
  return v;
}

int YamlInt(const std::string& path, const std::string& key, const YAML::Node& n, int min_value) {
  if (!n.IsDefined() || n.IsNull()) Fail(path, key, "expected an integer, got nothing");
  if (!n.IsScalar()) Fail(path, key, std::string("expected an integer, got ") + YamlKind(n));
  if (n.Tag() == "!") Fail(path, key, "expected an integer, got the quoted string '" + Excerpt(n.Scalar()) + "'");
  long long v = 0;
  if (!ParseInt(n.Scalar(), &v)) Fail(path, key, "expected an integer, got '" + Excerpt(n.Scalar()) + "'");
  if (v < min_value) Fail(path, key, "must be >= " + std::to_string(min_value) + ", got " + std::to_string(v));
  if (v > INT_MAX) Fail(path, key, "value " + std::to_string(v) + " is too large");
  return static_cast<int>(v);
}

std::string YamlString(const std::string& path, const std::string& key, const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return std::string();
  if (!n.IsScalar()) Fail(path, key, std::string("expected a string, got ") + YamlKind(n));
  return n.Scalar();
}

std::vector<double> YamlDoubleList(const std::string& path, const std::string& key, const YAML::Node& n) {
  if (!n.IsDefined() || !n.IsSequence())
    Fail(path, key, std::string("expected a list of numbers, got ") + YamlKind(n));
  std::vector<double> v;
  std::size_t i = 0;
  for (const YAML::Node& e : n) v.push_back(YamlDouble(path, key + "[" + std::to_string(i++) + "]", e));
  return v;
}

void EmitDoubleList(YAML::Emitter& out, const double* v, std::size_t n) {
  out << YAML::Flow << YAML::BeginSeq;
  for (std::size_t i = 0; i < n; ++i) out << FormatDouble(v[i]);
  out << YAML::EndSeq;
}

std::string EmitterText(const std::string& path, const YAML::Emitter& out) {
  if (!out.good()) Fail(path, "", "YAML emitter error: " + out.GetLastError());
  return std::string(out.c_str(), out.size()) + "\n";
}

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
  } catch (const YAML::Exception& e) {
    Fail(path, "", std::string("YAML error: ") + e.what());
  } catch (const cv::Exception& e) {
    Fail(path, "", "OpenCV FileStorage error: " + e.err);
  } catch (const std::bad_alloc&) {
    Fail(path, "", "out of memory");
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
    Fail(path, "", "no camera " + std::to_string(index) + " (the file holds " + std::to_string(n) +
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
