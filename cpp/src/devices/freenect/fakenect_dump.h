#pragma once
// The dump folder fakenect will replay (FAKENECT_PATH), checked before fakenect touches it.
//
// fakenect 0.5.3 reads FAKENECT_PATH/INDEX.txt lazily, on the first freenect_process_events, one line per
// call: each line names a file TYPE-RECTIME-TIMESTAMP.ext in the folder (`d`: "P5 640 480 65535\n" + 640x480
// native-endian uint16 11-bit codes; `r`: "P6 640 480 255\n" + 640x480 RGB; `a`: the raw bytes of a
// freenect_raw_tilt_state). It calls exit(1) when FAKENECT_PATH is unset, INDEX.txt or a listed file is
// missing, or a header has no newline, and reads past its buffer when an image file is short; an empty line
// or the end of INDEX.txt ends the playback. Checking all of that here turns each of those into a
// DeviceError naming the file.
#include <string>

namespace stereorig::devices::freenect {

struct FakenectDump {
  std::string path;      // FAKENECT_PATH
  int depth_frames = 0;  // `d` lines before the end of the playback
  int rgb_frames = 0;    // `r` lines
  int tilt_records = 0;  // `a` lines
  int entries() const { return depth_frames + rgb_frames + tilt_records; }
};

// Reads FAKENECT_PATH and validates its dump; throws DeviceError("<uri>: ...") naming the problem. A dump
// without a single depth or colour frame counts as "no device".
FakenectDump CheckFakenectDump(const std::string& uri);

}  // namespace stereorig::devices::freenect
