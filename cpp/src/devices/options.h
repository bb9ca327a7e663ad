#pragma once
// Typed access to DeviceOptions with loud failures: a value that does not parse, or an option no one read
// (a typo such as "sped=2"), throws InvalidArgument naming it and the uri.
#include <set>
#include <string>

#include "stereorig/devices/device.h"

namespace stereorig::devices {

class OptionReader {
 public:
  OptionReader(const DeviceOptions& options, std::string uri) : options_(options), uri_(std::move(uri)) {}
  bool Has(const std::string& name) const { return options_.count(name) != 0; }
  std::string String(const std::string& name, const std::string& fallback);
  double Double(const std::string& name, double fallback);
  int Int(const std::string& name, int fallback);
  // Accepts 1/0, true/false, yes/no, on/off.
  bool Bool(const std::string& name, bool fallback);
  // Throws InvalidArgument listing every option that was never read.
  void RequireAllUsed() const;

 private:
  const DeviceOptions& options_;
  std::string uri_;
  std::set<std::string> used_;
};

}  // namespace stereorig::devices
