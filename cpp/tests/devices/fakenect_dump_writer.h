#pragma once
// Writes fakenect dump folders from a known scene, exactly as fakenect 0.5.3 reads them (fakenect.c), so
// tests can replay them through the real libfreenect API (LD_LIBRARY_PATH=/usr/lib/<triplet>/fakenect,
// FAKENECT_PATH=<folder>) and compare what the freenect backend returns against the scene.
//
// Format: INDEX.txt lists one file name per line, TYPE-RECTIME-TIMESTAMP.ext, in playback order; fakenect
// parses it with "%c-%lf-%u-%*s" (RECTIME: host seconds of the recording, which paces the replay;
// TIMESTAMP: the Kinect's 32-bit frame clock). `d` files (.pgm): "P5 640 480 65535\n" + 640x480 uint16
// 11-bit codes in native byte order; `r` (.ppm): "P6 640 480 255\n" + 640x480 RGB; `a` (.dump): the
// 12 bytes of a freenect_raw_tilt_state (int16 accelerometer x, y, z; int8 tilt_angle in half degrees; one
// pad byte; int32 tilt_status). tests/fakenect_dump.py writes the same format from Python.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace fakenect_test {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr double kTicksPerSecond = 60e6;  // the Kinect frame clock (cpp/src/devices/freenect/README.md)

// The backend's documented raw-code -> depth formula, z[m] = 1 / (kC1 * raw + kC0), and its inverse.
constexpr double kC1 = -0.0030711016;
constexpr double kC0 = 3.3309495161;
constexpr std::uint16_t kNoMeasurement = 2047;

// The 11-bit code a Kinect reports for a depth of `mm` (0 or less: no measurement).
inline std::uint16_t RawFromMm(double mm) {
  if (mm <= 0) return kNoMeasurement;
  return static_cast<std::uint16_t>(std::lround((1000.0 / mm - kC0) / kC1));
}
// How far the backend's millimetres may be from the true depth `mm`: half a code step, |dz/draw| / 2 =
// |kC1| z^2 / 2 (1.01: the step grows within the half code, z <= 4 m), plus 0.5 mm for rounding to integers.
inline double QuantizationBoundMm(double mm) {
  const double z = mm / 1000.0;
  return 0.5 + 1.01 * std::abs(kC1) / 2.0 * z * z * 1000.0;
}

// The scene of frame k: a tilted wall z = 2000 + 0.5 x mm, a box at 1200 mm (x in [200 + 8k, 400 + 8k),
// y in [150, 330)), and a band with no measurement (x < 40).
inline double SceneDepthMm(int x, int y, int k) {
  if (x < 40) return 0.0;
  if (x >= 200 + 8 * k && x < 400 + 8 * k && y >= 150 && y < 330) return 1200.0;
  return 2000.0 + 0.5 * x;
}
inline std::vector<std::uint16_t> SceneRaw(int k) {
  std::vector<std::uint16_t> raw(kWidth * kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) raw[y * kWidth + x] = RawFromMm(SceneDepthMm(x, y, k));
  return raw;
}
// A deterministic colour pattern that differs per pixel and per frame.
inline void ScenePixel(int x, int y, int k, std::uint8_t rgb[3]) {
  rgb[0] = static_cast<std::uint8_t>((x + 3 * k) & 255);
  rgb[1] = static_cast<std::uint8_t>((2 * y + x / 4) & 255);
  rgb[2] = static_cast<std::uint8_t>(((x ^ y) + 7 * k) & 255);
}
inline std::vector<std::uint8_t> SceneRgb(int k) {
  std::vector<std::uint8_t> rgb(kWidth * kHeight * 3);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) ScenePixel(x, y, k, &rgb[(y * kWidth + x) * 3]);
  return rgb;
}

// Folders made by MakeTempDir, removed when the process exits normally.
struct TempDirs {
  std::vector<std::string> dirs;
  ~TempDirs() {
    std::error_code ignored;
    for (const std::string& d : dirs) std::filesystem::remove_all(d, ignored);
  }
};
inline TempDirs& CreatedTempDirs() {
  static TempDirs dirs;
  return dirs;
}

// A fresh empty folder under $TMPDIR (or /tmp).
inline std::string MakeTempDir(const std::string& tag) {
  const char* base = std::getenv("TMPDIR");
  std::string pattern = std::string(base && *base ? base : "/tmp") + "/stereorig-fakenect-" + tag + "-XXXXXX";
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  if (!mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
  CreatedTempDirs().dirs.push_back(buf.data());
  return buf.data();
}

class DumpWriter {
 public:
  explicit DumpWriter(std::string dir) : dir_(std::move(dir)) { mkdir(dir_.c_str(), 0755); }
  ~DumpWriter() { Finish(); }
  const std::string& dir() const { return dir_; }

  void Depth(double rectime, std::uint32_t timestamp, const std::vector<std::uint16_t>& raw) {
    WriteFile('d', rectime, timestamp, "pgm", "P5 640 480 65535\n", raw.data(), raw.size() * 2);
  }
  void Rgb(double rectime, std::uint32_t timestamp, const std::vector<std::uint8_t>& rgb) {
    WriteFile('r', rectime, timestamp, "ppm", "P6 640 480 255\n", rgb.data(), rgb.size());
  }
  // accelerometer counts (819 per g), tilt angle in half degrees, status 0 stopped / 1 limit / 4 moving.
  void Tilt(double rectime, std::uint32_t timestamp, std::int16_t ax, std::int16_t ay, std::int16_t az,
            std::int8_t tilt_half_degrees, std::int32_t status) {
    std::uint8_t bytes[12] = {};
    std::memcpy(bytes + 0, &ax, 2);
    std::memcpy(bytes + 2, &ay, 2);
    std::memcpy(bytes + 4, &az, 2);
    std::memcpy(bytes + 6, &tilt_half_degrees, 1);
    std::memcpy(bytes + 8, &status, 4);
    WriteFile('a', rectime, timestamp, "dump", "", bytes, sizeof bytes);
  }
  // A line of INDEX.txt as is (for broken dumps).
  void IndexLine(const std::string& line) { lines_.push_back(line); }
  // The name the next file of this type would get (for tests that damage it).
  static std::string FileName(char type, double rectime, std::uint32_t timestamp, const char* ext) {
    char name[96];
    std::snprintf(name, sizeof name, "%c-%.6f-%u.%s", type, rectime, timestamp, ext);
    return name;
  }
  void Finish() {
    std::ofstream index(dir_ + "/INDEX.txt", std::ios::binary | std::ios::trunc);
    for (const std::string& l : lines_) index << l << "\n";
  }

  // A standard dump: `sets` frame sets of the scene, one every 1/30 s; depth of set k at timestamp
  // first_ts + k * 2,000,000 ticks, its colour 1000 ticks later; optionally a tilt record first.
  static constexpr std::uint32_t kTicksPerFrame = 2000000;
  void StandardSets(int sets, std::uint32_t first_ts = 1000000, double first_rectime = 1.0, int first_k = 0) {
    for (int i = 0; i < sets; ++i) {
      const int k = first_k + i;
      const double t = first_rectime + i / 30.0;
      const std::uint32_t ts = first_ts + static_cast<std::uint32_t>(i) * kTicksPerFrame;
      Depth(t, ts, SceneRaw(k));
      Rgb(t + 0.001, ts + 1000, SceneRgb(k));
    }
  }

 private:
  void WriteFile(char type, double rectime, std::uint32_t timestamp, const char* ext, const std::string& header,
                 const void* data, std::size_t bytes) {
    const std::string name = FileName(type, rectime, timestamp, ext);
    std::ofstream f(dir_ + "/" + name, std::ios::binary | std::ios::trunc);
    f << header;
    f.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
    lines_.push_back(name);
  }

  std::string dir_;
  std::vector<std::string> lines_;
};

}  // namespace fakenect_test
