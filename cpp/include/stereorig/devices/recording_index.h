#pragma once
// The table of contents of a portable recording: DIR/frames.csv parsed and checked, grouped by frame set.
#include <cstdint>
#include <string>
#include <vector>

#include "stereorig/devices/device.h"

namespace stereorig {

struct RecordedFrame {
  StreamType stream = StreamType::kDepth;
  int sensor = 0;  // "color_1" in frames.csv: the rig's right camera
  std::int64_t index = 0;
  double timestamp = 0;
  double host_time = 0;
  std::string file;  // absolute path
};

struct RecordedSet {
  std::int64_t number = 0;
  std::vector<RecordedFrame> frames;
};

struct RecordingIndex {
  std::string directory;
  std::vector<StreamType> streams;  // in order of first appearance
  std::vector<RecordedSet> sets;
  std::string warning;  // non-empty when the index was cut short and only its complete sets are replayed
};

// Throws DeviceError naming the file and line for a missing directory, a missing, non-regular or malformed
// frames.csv (non-finite or decreasing timestamps, set numbers out of range or order, frame paths that leave the
// recording), or a frame file that does not exist. A last line cut short is dropped with `warning` set.
RecordingIndex ReadRecordingIndex(const std::string& directory);

}  // namespace stereorig
