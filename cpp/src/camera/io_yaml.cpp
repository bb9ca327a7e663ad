// yaml-cpp helpers for the ROS and Kalibr formats and for format detection: guarded parsing, typed
// accessors whose errors name the key, and emitting.
#include <yaml-cpp/yaml.h>

#include <climits>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "io_common.h"

namespace stereorig {
namespace io_internal {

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
  if (!n.IsDefined() || !n.IsSequence()) Fail(path, key, std::string("expected a list of numbers, got ") + YamlKind(n));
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

}  // namespace io_internal
}  // namespace stereorig
