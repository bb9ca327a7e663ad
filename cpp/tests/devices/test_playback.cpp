// playback:// against recordings written by DirectoryRecorder from frames of known content.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "devices/frames.h"
#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"
#include "stereorig/devices/recording.h"

namespace stereorig {
namespace {

namespace fs = std::filesystem;

struct Recorded {
  std::vector<cv::Mat> depth, color;
};

// Writes `n` sets (depth 1 mm + RGB, 32x24) 0.05 s apart in host time, 1/30 s apart in device time.
Recorded WriteRecording(const fs::path& dir, int n) {
  fs::remove_all(dir);
  Recorded out;
  DirectoryRecorder rec(dir.string());
  rec.SetIntrinsics(StreamType::kColor,
                    CameraModel(ModelId::kPlumbBob, 32, 24, {30.0, 31.0, 15.5, 11.5, 0.1, -0.01, 0, 0, 0}));
  for (int i = 0; i < n; ++i) {
    std::uint8_t *dp, *cp;
    Frame d = devices::AllocateFrame(StreamType::kDepth, PixelFormat::kDepth1mm, 32, 24, &dp);
    Frame c = devices::AllocateFrame(StreamType::kColor, PixelFormat::kRgb888, 32, 24, &cp);
    cv::randu(d.Mat(), 0, 10000);
    cv::randu(c.Mat(), 0, 255);
    d.index = c.index = 100 + i;
    d.timestamp = c.timestamp = 5.0 + i / 30.0;
    d.host_time = c.host_time = 1000.0 + 0.05 * i;
    out.depth.push_back(d.Mat().clone());
    out.color.push_back(c.Mat().clone());
    FrameSet set;
    set.index = i;
    set.frames = {d, c};
    rec.Write(set);
  }
  rec.Close();
  return out;
}

fs::path TempDir(const char* name) {
  return fs::temp_directory_path() / (std::string("stereorig_") + name + "_" + std::to_string(::getpid()));
}

TEST(Playback, ReplaysFramesExactly) {
  const fs::path dir = TempDir("play");
  const Recorded rec = WriteRecording(dir, 6);
  auto dev = OpenDevice("playback://" + dir.string() + "?speed=0");
  ASSERT_EQ(dev->Info().streams.size(), 2u);
  const StreamInfo* depth = dev->Info().Find(StreamType::kDepth);
  ASSERT_NE(depth, nullptr);
  EXPECT_EQ(depth->default_mode, (VideoMode{32, 24, 30, PixelFormat::kDepth1mm}));
  dev->Start({});
  for (int i = 0; i < 6; ++i) {
    const auto set = dev->Read(2.0);
    ASSERT_TRUE(set);
    EXPECT_EQ(set->index, i);
    const Frame* d = set->Find(StreamType::kDepth);
    const Frame* c = set->Find(StreamType::kColor);
    ASSERT_TRUE(d && c);
    EXPECT_EQ(cv::norm(d->Mat(), rec.depth[i], cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(c->Mat(), rec.color[i], cv::NORM_INF), 0);
    EXPECT_EQ(d->index, 100 + i);
    EXPECT_NEAR(d->timestamp, 5.0 + i / 30.0, 1e-9);
  }
  EXPECT_FALSE(dev->Read(2.0));  // the end of the recording
  EXPECT_EQ(dev->Stats().dropped, 0);
  EXPECT_DOUBLE_EQ(dev->Intrinsics(StreamType::kColor).fx(), 30.0);
  EXPECT_THROW(dev->Intrinsics(StreamType::kDepth), DeviceError);  // no depth.yaml was recorded
  fs::remove_all(dir);
}

TEST(Playback, RealTimePacingLoopAndStreamSubset) {
  const fs::path dir = TempDir("pace");
  WriteRecording(dir, 5);
  auto dev = OpenDevice("playback://" + dir.string(), {{"loop", "1"}});
  StartOptions only_depth;
  only_depth.streams[StreamType::kDepth] = {};
  dev->Start(only_depth);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::int64_t> indices;
  for (int i = 0; i < 7; ++i) {
    const auto set = dev->Read(2.0);
    ASSERT_TRUE(set);
    ASSERT_EQ(set->frames.size(), 1u);
    indices.push_back(set->frames[0].index);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(indices, (std::vector<std::int64_t>{100, 101, 102, 103, 104, 100, 101}));  // looped
  // Recorded 0.05 s apart: the first loop takes 0.2 s, the second starts right after it.
  EXPECT_GT(seconds, 0.2);
  EXPECT_LT(seconds, 1.5);
  dev->Stop();
  EXPECT_THROW(dev->Read(0.1), DeviceError);
}

TEST(Playback, FastPlaybackNeverDrops) {
  const fs::path dir = TempDir("fast");
  WriteRecording(dir, 20);
  auto dev = OpenDevice("playback://" + dir.string() + "?speed=0");
  StartOptions small_queue;
  small_queue.queue_size = 2;
  dev->Start(small_queue);
  int n = 0;
  while (auto set = dev->Read(2.0)) {
    EXPECT_EQ(set->index, n);
    ++n;
    std::this_thread::sleep_for(std::chrono::milliseconds(3));  // a slow reader
  }
  EXPECT_EQ(n, 20);
  EXPECT_EQ(dev->Stats().dropped, 0);
  fs::remove_all(dir);
}

TEST(Playback, BadRecordingsAndOptions) {
  EXPECT_THROW(OpenDevice("playback:///no/such/dir"), DeviceError);
  EXPECT_THROW(OpenDevice("playback://"), InvalidArgument);
  const fs::path dir = TempDir("bad");
  WriteRecording(dir, 2);
  EXPECT_THROW(OpenDevice("playback://" + dir.string() + "?sped=2"), InvalidArgument);
  auto dev = OpenDevice("playback://" + dir.string());
  StartOptions ir;
  ir.streams[StreamType::kIr] = {};
  EXPECT_THROW(dev->Start(ir), DeviceError);
  fs::remove(dir / "depth" / "000001.png");
  EXPECT_THROW(OpenDevice("playback://" + dir.string()), DeviceError);  // frames.csv names a missing file
  {
    std::ofstream csv(dir / "frames.csv");
    csv << "set,stream,index\n";
  }
  EXPECT_THROW(OpenDevice("playback://" + dir.string()), DeviceError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stereorig
