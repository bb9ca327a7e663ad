#include "stereorig/core/error.h"

namespace stereorig {

void Require(bool ok, const char* argument, const std::string& expected) {
  if (!ok) throw InvalidArgument(std::string(argument) + ": " + expected);
}

}  // namespace stereorig
