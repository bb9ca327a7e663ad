#include "devices/options.h"

#include <cctype>
#include <cstdlib>

#include "stereorig/core/error.h"

namespace stereorig::devices {

std::string OptionReader::String(const std::string& name, const std::string& fallback) {
  used_.insert(name);
  const auto it = options_.find(name);
  return it == options_.end() ? fallback : it->second;
}

double OptionReader::Double(const std::string& name, double fallback) {
  used_.insert(name);
  const auto it = options_.find(name);
  if (it == options_.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0')
    throw InvalidArgument(name + ": expected a number, got '" + it->second + "' (" + uri_ + ")");
  return v;
}

int OptionReader::Int(const std::string& name, int fallback) {
  used_.insert(name);
  const auto it = options_.find(name);
  if (it == options_.end()) return fallback;
  char* end = nullptr;
  const long v = std::strtol(it->second.c_str(), &end, 10);
  if (it->second.empty() || *end != '\0' || v < -2147483647L || v > 2147483647L)
    throw InvalidArgument(name + ": expected an integer, got '" + it->second + "' (" + uri_ + ")");
  return static_cast<int>(v);
}

bool OptionReader::Bool(const std::string& name, bool fallback) {
  used_.insert(name);
  const auto it = options_.find(name);
  if (it == options_.end()) return fallback;
  std::string v;
  for (char c : it->second) v += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (v == "1" || v == "true" || v == "yes" || v == "on") return true;
  if (v == "0" || v == "false" || v == "no" || v == "off") return false;
  throw InvalidArgument(name + ": expected true or false, got '" + it->second + "' (" + uri_ + ")");
}

void OptionReader::RequireAllUsed() const {
  std::string unknown, known;
  for (const auto& [key, value] : options_)
    if (!used_.count(key)) unknown += (unknown.empty() ? "'" : ", '") + key + "'";
  if (unknown.empty()) return;
  for (const auto& name : used_) known += (known.empty() ? "" : ", ") + name;
  throw InvalidArgument("options: unknown " + unknown + " for " + uri_ +
                        (known.empty() ? " (this backend takes none)" : " (known: " + known + ")"));
}

}  // namespace stereorig::devices
