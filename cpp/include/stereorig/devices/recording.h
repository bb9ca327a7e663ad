#pragma once
// The portable recording format every backend can write and the playback backend reads:
//   DIR/frames.csv            one row per frame: set,stream,index,timestamp,host_time,file
//   DIR/<stream>/<set>.png    depth and IR as 16-bit grey PNG, colour as 8-bit RGB PNG; a stereo rig's right
//                             camera (Frame::sensor 1) as <stream>_1 (e.g. color/ and color_1/)
//   DIR/<stream>.yaml         the stream's intrinsics (ROS camera_info), when given
// PNG is lossless, so depth in millimetres survives exactly; timestamps are written with 9 decimals.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "stereorig/camera/camera_model.h"
#include "stereorig/devices/device.h"

namespace stereorig {

class DirectoryRecorder {
 public:
  // Creates `directory` (and its parents). Throws DeviceError if it holds a frames.csv already, unless
  // `overwrite`. PNG encoding runs on a background thread; Write blocks only when `max_pending` sets wait.
  //
  // Crash-safe: frames.csv gets a set's lines only once all of its PNGs are written, in one write, flushed at
  // once and fsynced at least once a second, so a killed recorder leaves every complete set replayable. With
  // `overwrite`, the new recording is made in a folder beside it and swapped in (one atomic rename exchange)
  // when its first set is complete: until then the old recording stays whole, afterwards no stale frame of
  // it remains. A recorder closed before its first set leaves the old recording untouched.
  explicit DirectoryRecorder(const std::string& directory, bool overwrite = false, std::size_t max_pending = 64);
  ~DirectoryRecorder();
  DirectoryRecorder(const DirectoryRecorder&) = delete;
  DirectoryRecorder& operator=(const DirectoryRecorder&) = delete;

  void SetIntrinsics(StreamType stream, const CameraModel& camera);
  // Queues a frame set (its pixels are shared, not copied). Throws DeviceError if an earlier write failed.
  void Write(const FrameSet& set);
  // Writes everything queued and closes frames.csv; idempotent. Throws DeviceError if a write failed.
  void Close();
  std::int64_t sets_written() const;
  const std::string& directory() const { return directory_; }

 private:
  void Run();
  void WriteSet(const FrameSet& set, std::int64_t number);

  void SwapInNewRecording();

  std::string directory_;
  std::string writing_dir_;  // directory_, or the staging folder beside it until the first set (overwrite)
  bool swap_pending_ = false;
  double last_sync_ = 0.0;  // steady-clock seconds of the last fsync of frames.csv
  std::size_t max_pending_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<FrameSet> pending_;
  bool closing_ = false;
  bool closed_ = false;
  std::string error_;
  std::int64_t queued_ = 0;
  std::int64_t written_ = 0;
  std::FILE* csv_ = nullptr;
  std::thread worker_;
};

}  // namespace stereorig
