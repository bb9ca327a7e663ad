#include "stereorig/devices/recording_index.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>

#include "stereorig/core/error.h"

namespace stereorig {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double Number(const std::string& text, const std::string& where, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') throw DeviceError(where + ": " + what + ": expected a number, got '" + text + "'");
  if (!std::isfinite(v)) throw DeviceError(where + ": " + what + ": expected a finite number, got '" + text + "'");
  return v;
}

// Set numbers and frame indices: integers, the set numbers within what a recorder can reach (a set per
// microsecond for three years).
std::int64_t Integer(const std::string& text, const std::string& where, const char* what, std::int64_t lo,
                     std::int64_t hi) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
    throw DeviceError(where + ": " + what + ": expected an integer in [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "], got '" + text + "'");
  return v;
}

// A frame file's path as frames.csv gives it: relative, inside the recording (no "..", no absolute path).
std::string FramePath(const std::string& directory, const std::string& relative, const std::string& where) {
  const fs::path rel(relative);
  bool escapes = relative.empty() || rel.is_absolute() || rel.has_root_name();
  for (const fs::path& part : rel) escapes = escapes || part == "..";
  if (escapes) throw DeviceError(where + ": frame file '" + relative + "' is not a path inside the recording");
  return (fs::path(directory) / rel).string();
}

constexpr std::int64_t kMaxSetNumber = 100'000'000'000'000;         // 1e14
constexpr std::uintmax_t kMaxIndexBytes = std::uintmax_t{1} << 32;  // 4 GiB: ~50 M frames

}  // namespace

RecordingIndex ReadRecordingIndex(const std::string& directory) {
  RecordingIndex index;
  index.directory = directory;
  if (!fs::is_directory(directory)) throw DeviceError("playback://" + directory + ": no such recording directory");
  const fs::path csv = fs::path(directory) / "frames.csv";
  std::error_code ec;
  const fs::file_status status = fs::status(csv, ec);
  if (!fs::exists(status)) throw DeviceError(csv.string() + ": missing (not a stereorig recording)");
  // A FIFO or device would block the reader forever or never end.
  if (!fs::is_regular_file(status)) throw DeviceError(csv.string() + ": not a regular file");
  if (fs::file_size(csv, ec) > kMaxIndexBytes) throw DeviceError(csv.string() + ": larger than 4 GiB; not an index");
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw DeviceError(csv.string() + ": cannot read");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // A recorder writes whole lines, each set's at once: text after the last newline is a set it was writing
  // when it was killed or the disk filled.
  const std::size_t end = text.rfind('\n');
  const bool cut = end == std::string::npos ? !text.empty() : end + 1 < text.size();
  text.resize(end == std::string::npos ? 0 : end + 1);

  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "set,stream,index,timestamp,host_time,file")
    throw DeviceError(csv.string() + ":1: expected the header 'set,stream,index,timestamp,host_time,file'");
  std::map<std::pair<StreamType, int>, double> last_stamp;
  int number = 1;
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string where = csv.string() + ":" + std::to_string(number);
    const std::vector<std::string> f = SplitCsv(line);
    if (f.size() != 6) throw DeviceError(where + ": expected 6 fields, got " + std::to_string(f.size()));
    RecordedFrame frame;
    try {
      const std::size_t underscore = f[1].find('_');
      frame.stream = StreamFromName(f[1].substr(0, underscore));
      if (underscore != std::string::npos) {
        const std::string sensor = f[1].substr(underscore + 1);
        if (sensor.empty() || sensor.size() > 2 || sensor.find_first_not_of("0123456789") != std::string::npos)
          throw InvalidArgument("");
        frame.sensor = std::stoi(sensor);
      }
    } catch (const std::exception&) {
      throw DeviceError(where + ": unknown stream '" + f[1] + "'");
    }
    const std::int64_t set_number = Integer(f[0], where, "set", 0, kMaxSetNumber);
    frame.index = Integer(f[2], where, "index", std::numeric_limits<std::int64_t>::min(),
                          std::numeric_limits<std::int64_t>::max());
    frame.timestamp = Number(f[3], where, "timestamp");
    frame.host_time = Number(f[4], where, "host_time");
    frame.file = FramePath(directory, f[5], where);
    if (!fs::is_regular_file(frame.file)) throw DeviceError(where + ": frame file " + frame.file + " is missing");
    const auto key = std::make_pair(frame.stream, frame.sensor);
    const auto previous = last_stamp.find(key);
    if (previous != last_stamp.end() && frame.timestamp < previous->second)
      throw DeviceError(where + ": timestamp " + f[3] + " of " + f[1] + " is earlier than the one before it");
    last_stamp[key] = frame.timestamp;
    if (std::find(index.streams.begin(), index.streams.end(), frame.stream) == index.streams.end())
      index.streams.push_back(frame.stream);
    if (index.sets.empty() || index.sets.back().number != set_number) {
      if (!index.sets.empty() && set_number < index.sets.back().number)
        throw DeviceError(where + ": frame sets out of order");
      index.sets.push_back(RecordedSet{set_number, {}});
    }
    index.sets.back().frames.push_back(std::move(frame));
  }
  // A set with fewer frames than the one before it was cut short too (its last line lost).
  bool short_set = false;
  if (cut && index.sets.size() >= 2 &&
      index.sets.back().frames.size() < index.sets[index.sets.size() - 2].frames.size()) {
    index.sets.pop_back();
    short_set = true;
  }
  if (index.sets.empty()) throw DeviceError(csv.string() + ": the recording holds no complete frame set");
  if (cut)
    index.warning = csv.string() + ": the last line is cut (the recording was interrupted); replaying the " +
                    std::to_string(index.sets.size()) + " complete frame sets" +
                    (short_set ? " (the incomplete last set is left out)" : "");
  return index;
}

}  // namespace stereorig
