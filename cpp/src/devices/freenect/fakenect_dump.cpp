#include "devices/freenect/fakenect_dump.h"

#include <sys/stat.h>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "stereorig/core/error.h"

namespace stereorig::devices::freenect {
namespace {

constexpr long kDepthBytes = 640L * 480 * 2;
constexpr long kRgbBytes = 640L * 480 * 3;

struct ImageFile {
  const char* magic;  // "P5" / "P6"
  int maxval;
  long payload;
};

// Checks one `d` or `r` file: a one-line PGM/PPM header for 640x480, then at least `payload` bytes.
void CheckImage(const std::string& uri, const std::string& file, const ImageFile& expected) {
  std::FILE* fp = std::fopen(file.c_str(), "rb");
  if (!fp) throw DeviceError(uri + ": fakenect dump file " + file + " cannot be opened");
  char header[64] = {};
  const std::size_t got = std::fread(header, 1, sizeof header - 1, fp);
  std::fseek(fp, 0, SEEK_END);
  const long size = std::ftell(fp);
  std::fclose(fp);
  const std::string text(header, got);
  const std::size_t newline = text.find('\n');
  char magic[3] = {};
  int width = 0, height = 0, maxval = 0;
  if (newline == std::string::npos || std::sscanf(text.c_str(), "%2s %d %d %d", magic, &width, &height, &maxval) != 4 ||
      std::string(magic) != expected.magic || width != 640 || height != 480 || maxval != expected.maxval)
    throw DeviceError(uri + ": fakenect dump file " + file + " does not start with the one-line header '" +
                      expected.magic + " 640 480 " + std::to_string(expected.maxval) + "'");
  const long payload = size - static_cast<long>(newline + 1);
  if (payload < expected.payload)
    throw DeviceError(uri + ": fakenect dump file " + file + " has " + std::to_string(payload) +
                      " bytes of pixels, fakenect reads " + std::to_string(expected.payload));
}

}  // namespace

FakenectDump CheckFakenectDump(const std::string& uri) {
  const char* env = std::getenv("FAKENECT_PATH");
  if (!env || !*env)
    throw DeviceError(uri +
                      ": no device: fakenect is loaded (LD_LIBRARY_PATH) but FAKENECT_PATH is not set "
                      "to a dump folder");
  FakenectDump dump;
  dump.path = env;
  struct stat st{};
  if (stat(dump.path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw DeviceError(uri + ": no device: FAKENECT_PATH=" + dump.path + " is not a folder");
  const std::string index_path = dump.path + "/INDEX.txt";
  std::ifstream index(index_path, std::ios::binary);
  if (!index) throw DeviceError(uri + ": no device: the fakenect dump has no " + index_path);
  std::string line;
  while (std::getline(index, line)) {
    if (line.empty()) break;  // fakenect stops at an empty line as at the end of the file
    char type = 0;
    double rectime = 0;
    unsigned int timestamp = 0;
    if (std::sscanf(line.c_str(), "%c-%lf-%u", &type, &rectime, &timestamp) != 3)
      throw DeviceError(uri + ": " + index_path + " line '" + line + "' is not a file name TYPE-RECTIME-TIMESTAMP.ext");
    const std::string file = dump.path + "/" + line;
    if (type == 'd') {
      CheckImage(uri, file, {"P5", 65535, kDepthBytes});
      ++dump.depth_frames;
    } else if (type == 'r') {
      CheckImage(uri, file, {"P6", 255, kRgbBytes});
      ++dump.rgb_frames;
    } else {
      // `a` records and unknown types: fakenect only needs to be able to open them.
      std::ifstream f(file, std::ios::binary);
      if (!f) throw DeviceError(uri + ": fakenect dump file " + file + " cannot be opened");
      if (type == 'a') ++dump.tilt_records;
    }
  }
  if (dump.depth_frames + dump.rgb_frames == 0)
    throw DeviceError(uri + ": no device: the fakenect dump " + dump.path + " has no depth or colour frame");
  return dump;
}

}  // namespace stereorig::devices::freenect
