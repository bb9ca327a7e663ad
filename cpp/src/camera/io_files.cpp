// Calibration files: the error every reader throws, and reading / writing the file text with the guards
// that keep oversized, empty or binary files away from the parsers.
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "io_common.h"
#include "stereorig/core/atomic_file.h"

namespace stereorig {
namespace io_internal {

void Fail(const std::string& path, const std::string& key, const std::string& problem) {
  std::string msg = path + ": ";
  if (!key.empty()) msg += key + ": ";
  throw FormatError(msg + problem);
}

// ---- files -----------------------------------------------------------------------------------------

std::string ReadCalibrationText(const std::string& path) {
  Require(path.find('\0') == std::string::npos, "path", "a path without NUL bytes");
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status)) Fail(path, "", "cannot open: is a directory");
  // A FIFO or device would block the reader (uninterruptibly, from Python) or never end.
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    Fail(path, "", "not a regular file (a FIFO, device or socket); expected a calibration file");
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

void WriteCalibrationText(const std::string& path, const std::string& text) { WriteFileAtomically(path, text); }

}  // namespace io_internal
}  // namespace stereorig
