#pragma once
// Exceptions thrown by stereorig. Each maps to a Python exception deriving from the built-in
// named in its comment (bindings/errors.cpp), so Python users can catch either.
#include <stdexcept>
#include <string>

namespace stereorig {

// Base of everything stereorig throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A bad argument: wrong size, range, or combination (Python: ValueError).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

// A calibration file that cannot be read or written as asked (Python: stereorig.FormatError, a ValueError).
class FormatError : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

// A calibration problem the user must fix: too few views, degenerate geometry (Python: CalibrationError, a ValueError).
class CalibrationError : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

// A device or file-system fault: missing, unplugged, timeout (Python: stereorig.DeviceError, an OSError).
class DeviceError : public Error {
 public:
  using Error::Error;
};

// No frame arrived in time (Python: stereorig.DeviceError); a subclass so that loops can tell it apart.
class DeviceTimeout : public DeviceError {
 public:
  using DeviceError::DeviceError;
};

// Throws InvalidArgument("<argument>: <expected>") when `ok` is false. Keeps checks one line long.
void Require(bool ok, const char* argument, const std::string& expected);

}  // namespace stereorig
