#include "devices/playback/recording_index.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "stereorig/core/error.h"

namespace stereorig::devices {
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

double Number(const std::string& text, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') throw DeviceError(where + ": expected a number, got '" + text + "'");
  return v;
}

}  // namespace

RecordingIndex ReadRecordingIndex(const std::string& directory) {
  RecordingIndex index;
  index.directory = directory;
  if (!fs::is_directory(directory)) throw DeviceError("playback://" + directory + ": no such recording directory");
  const fs::path csv = fs::path(directory) / "frames.csv";
  std::ifstream in(csv);
  if (!in) throw DeviceError(csv.string() + ": missing (not a stereorig recording)");
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "set,stream,index,timestamp,host_time,file")
    throw DeviceError(csv.string() + ":1: expected the header 'set,stream,index,timestamp,host_time,file'");
  int number = 1;
  while (std::getline(in, line)) {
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
        if (sensor.empty() || sensor.find_first_not_of("0123456789") != std::string::npos) throw InvalidArgument("");
        frame.sensor = std::stoi(sensor);
      }
    } catch (const std::exception&) {
      throw DeviceError(where + ": unknown stream '" + f[1] + "'");
    }
    const auto set_number = static_cast<std::int64_t>(Number(f[0], where));
    frame.index = static_cast<std::int64_t>(Number(f[2], where));
    frame.timestamp = Number(f[3], where);
    frame.host_time = Number(f[4], where);
    frame.file = (fs::path(directory) / f[5]).string();
    if (!fs::is_regular_file(frame.file)) throw DeviceError(where + ": frame file " + frame.file + " is missing");
    if (std::find(index.streams.begin(), index.streams.end(), frame.stream) == index.streams.end())
      index.streams.push_back(frame.stream);
    if (index.sets.empty() || index.sets.back().number != set_number) {
      if (!index.sets.empty() && set_number < index.sets.back().number)
        throw DeviceError(where + ": frame sets out of order");
      index.sets.push_back(RecordedSet{set_number, {}});
    }
    index.sets.back().frames.push_back(std::move(frame));
  }
  if (index.sets.empty()) throw DeviceError(csv.string() + ": the recording holds no frames");
  return index;
}

}  // namespace stereorig::devices
