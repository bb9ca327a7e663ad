// Native .oni recording of the virtual camera through OpenNI2's recorder, and playback through Debian's
// libOniFile (openni2:///path.oni): the frames that come back are checked pixel by pixel against the
// analytic scene at the index of the live frame they were recorded from.
//
// OpenNI2's recorder renumbers: the k-th recorded frame of a stream plays back with index k (from 1) and
// timestamp = its live timestamp minus the stream's first recorded one. The scene moves with the live
// index, so each played-back frame tells which live frame it was. Streams are recorded independently (a
// stream may have a frame more than another at either end), so checks go stream by stream.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <thread>

#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"
#include "test_openni2_scene_check.h"
#include "virtual_camera/scene.h"

namespace stereorig {
namespace {

const char* kVcam = "openni2://stereorig-vcam/0";
constexpr std::uint64_t kPeriod = 33333;  // us at 30 fps

struct TempFile {
  std::string path;
  explicit TempFile(const std::string& name)
      : path((std::filesystem::temp_directory_path() / ("stereorig_" + name + "_" + std::to_string(getpid()) + ".oni"))
                 .string()) {}
  ~TempFile() { std::remove(path.c_str()); }
};

StartOptions ThreeStreams() {
  StartOptions o;
  o.streams[StreamType::kDepth] = ModeRequest{320, 240, 30, PixelFormat::kDepth100um};
  o.streams[StreamType::kColor] = ModeRequest{320, 240, 30, PixelFormat::kYuv422};
  o.streams[StreamType::kIr] = ModeRequest{320, 240, 30, PixelFormat::kGray16};
  return o;
}

PixelFormat ModeFormat(StreamType t) {
  return t == StreamType::kDepth ? PixelFormat::kDepth100um
                                 : (t == StreamType::kColor ? PixelFormat::kYuv422 : PixelFormat::kGray16);
}

// Records `sets` frame sets of the virtual camera; returns the live depth indices read while recording.
std::vector<std::int64_t> Record(const std::string& path, int sets) {
  std::unique_ptr<Device> d = OpenDevice(kVcam);
  d->Start(ThreeStreams());
  d->StartRecording(path);
  std::vector<std::int64_t> live;
  for (int i = 0; i < sets; ++i) {
    const std::optional<FrameSet> set = d->Read(2.0);
    if (!set) throw std::runtime_error("live read failed");
    live.push_back(set->Find(StreamType::kDepth)->index);
  }
  d->StopRecording();
  // Streaming goes on after the recorder is gone.
  const std::optional<FrameSet> after = d->Read(2.0);
  if (!after || after->Find(StreamType::kDepth)->index <= live.back()) throw std::runtime_error("no frames after");
  d->Close();
  return live;
}

// The live index whose scene the frame shows, searched near the live indices; -1 if none.
std::int64_t LiveIndexOf(const Frame& f, const std::vector<std::int64_t>& live) {
  for (std::int64_t i = live.front() - 3; i <= live.back() + 3; ++i)
    if (test::CompareWithScene(f, test::Full(320, 240), i, ModeFormat(f.stream), /*first_only=*/true).empty())
      return i;  // every pixel matches
  return -1;
}

// Pixels of every frame of a playback, by stream and played-back index.
using Played = std::map<std::pair<StreamType, std::int64_t>, cv::Mat>;
Played ByIndex(const std::vector<FrameSet>& sets) {
  Played out;
  for (const FrameSet& s : sets)
    for (const Frame& f : s.frames) out[{f.stream, f.index}] = f.Mat().clone();
  return out;
}

std::vector<FrameSet> ReadAll(Device& d, std::size_t limit = 1000) {
  std::vector<FrameSet> sets;
  while (sets.size() < limit) {
    std::optional<FrameSet> s = d.Read(3.0);
    if (!s) break;
    sets.push_back(std::move(*s));
  }
  return sets;
}

TEST(Openni2Playback, PlaysBackTheRecordedFramesExactly) {
  TempFile file("exact");
  const std::vector<std::int64_t> live = Record(file.path, 8);
  {
    std::unique_ptr<Device> p = OpenDevice("openni2://" + file.path + "?speed=0");
    EXPECT_EQ(p->Info().uri, "openni2://" + file.path);
    for (StreamType t : {StreamType::kDepth, StreamType::kColor, StreamType::kIr}) {
      ASSERT_NE(p->Info().Find(t), nullptr) << StreamName(t);
      EXPECT_EQ(p->Info().Find(t)->modes, (std::vector<VideoMode>{{320, 240, 30, ModeFormat(t)}}));
    }
    p->Start(StartOptions{});  // the default leaves IR out when there is colour
    EXPECT_EQ(p->ActiveModes().size(), 2u);
  }
  // Stop + Start would continue where the player stopped: open again to start over.
  std::unique_ptr<Device> p = OpenDevice("openni2://" + file.path + "?speed=0");
  p->Start(ThreeStreams());
  const std::vector<FrameSet> sets = ReadAll(*p);
  ASSERT_GE(sets.size(), live.size() - 2);  // the recorder starts a frame or two late at most
  ASSERT_LE(sets.size(), live.size() + 3);
  std::map<StreamType, std::int64_t> first, previous;
  for (std::size_t k = 0; k < sets.size(); ++k) {
    SCOPED_TRACE("playback set " + std::to_string(k));
    ASSERT_EQ(sets[k].frames.size(), 3u);
    std::int64_t lo = INT64_MAX, hi = INT64_MIN;
    for (const Frame& f : sets[k].frames) {
      SCOPED_TRACE(StreamName(f.stream));
      const std::int64_t i = LiveIndexOf(f, live);  // exact pixels (YUV within its rounding) or -1
      ASSERT_GE(i, 0) << "the played-back frame matches no live frame";
      if (!first.count(f.stream)) first[f.stream] = i - (f.index - 1);
      EXPECT_EQ(f.index, i - first[f.stream] + 1) << "renumbered from 1 in recording order";
      EXPECT_EQ(f.timestamp, static_cast<double>(static_cast<std::uint64_t>(i - first[f.stream]) * kPeriod) * 1e-6);
      // Increasing; not necessarily by 1: a late stream thread of the virtual camera may deliver two frames
      // before another stream's one, and the set keeps the newer (FrameAssembler's rule).
      if (previous.count(f.stream)) EXPECT_GT(f.index, previous[f.stream]);
      previous[f.stream] = f.index;
      lo = std::min(lo, i);
      hi = std::max(hi, i);
    }
    EXPECT_LE(hi - lo, 1) << "a set holds frames of one instant, or of neighbouring ones";
  }
  EXPECT_EQ(p->Stats().dropped, 0);
  EXPECT_FALSE(p->Read(1.0).has_value());  // still at the end
  // The recorded fields of view give the same intrinsics as the live camera.
  const CameraModel k = p->Intrinsics(StreamType::kDepth);
  EXPECT_NEAR(k.fx(), 160.0 / std::tan(vcam::kDefaultHfov / 2), 1e-9);
  EXPECT_DOUBLE_EQ(k.cx(), 159.5);
}

// One stream, so that every recorded frame must come back: fast playback waits for the reader.
TEST(Openni2Playback, FastPlaybackDropsNothingWithASlowReader) {
  TempFile file("fast");
  StartOptions depth_only;
  depth_only.streams[StreamType::kDepth] = ModeRequest{320, 240, 30, PixelFormat::kDepth100um};
  std::vector<std::int64_t> live;
  {
    std::unique_ptr<Device> d = OpenDevice(kVcam);
    d->Start(depth_only);
    d->StartRecording(file.path);
    for (int i = 0; i < 6; ++i) live.push_back(d->Read(2.0)->frames[0].index);
    d->StopRecording();
  }
  std::unique_ptr<Device> p = OpenDevice("openni2://" + file.path + "?speed=0");
  StartOptions o = depth_only;
  o.queue_size = 2;
  p->Start(o);
  std::vector<FrameSet> sets;
  while (std::optional<FrameSet> s = p->Read(3.0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // slower than the player could go
    sets.push_back(std::move(*s));
  }
  ASSERT_GE(sets.size(), live.size());  // every frame read while recording, maybe one more
  const std::int64_t first = LiveIndexOf(sets[0].frames[0], live);
  ASSERT_GE(first, 0);
  for (std::size_t k = 0; k < sets.size(); ++k) {
    const Frame& f = sets[k].frames[0];
    EXPECT_EQ(f.index, static_cast<std::int64_t>(k) + 1);
    EXPECT_EQ(LiveIndexOf(f, live), first + static_cast<std::int64_t>(k));
  }
  EXPECT_EQ(p->Stats().dropped, 0);
}

TEST(Openni2Playback, LoopsBackToTheFirstFrame) {
  TempFile file("loop");
  Record(file.path, 6);
  std::unique_ptr<Device> once = OpenDevice("openni2://" + file.path + "?speed=0");
  once->Start(ThreeStreams());
  const std::vector<FrameSet> pass = ReadAll(*once);
  once->Close();
  ASSERT_GE(pass.size(), 4u);

  const Played first_pass = ByIndex(pass);
  std::unique_ptr<Device> p = OpenDevice("openni2://" + file.path + "?speed=0&loop=1");
  p->Start(ThreeStreams());
  int wraps = 0;
  std::int64_t last_depth = 0;
  for (std::size_t k = 0; k < 2 * pass.size() + 2; ++k) {
    const std::optional<FrameSet> s = p->Read(3.0);
    ASSERT_TRUE(s.has_value()) << "a looping recording never ends";
    for (const Frame& f : s->frames) {
      auto it = first_pass.find({f.stream, f.index});
      if (it != first_pass.end())  // (the longest stream's last frame may be missing from the first pass)
        EXPECT_EQ(cv::norm(f.Mat(), it->second, cv::NORM_INF), 0.0) << "set " << k << " " << StreamName(f.stream);
    }
    const std::int64_t depth = s->Find(StreamType::kDepth)->index;
    if (depth < last_depth) {
      ++wraps;
      EXPECT_LE(depth, 2) << "starts again at the beginning";
    }
    last_depth = depth;
  }
  EXPECT_GE(wraps, 2);
}

TEST(Openni2Playback, SeeksByStartFrame) {
  TempFile file("seek");
  Record(file.path, 8);
  std::unique_ptr<Device> whole = OpenDevice("openni2://" + file.path + "?speed=0");
  whole->Start(ThreeStreams());
  const std::vector<FrameSet> pass = ReadAll(*whole);
  whole->Close();
  ASSERT_GE(pass.size(), 6u);

  // Real-time speed after the skip: the skipped part goes as fast as possible.
  std::unique_ptr<Device> p = OpenDevice("openni2://" + file.path + "?speed=1&start_frame=5");
  p->Start(ThreeStreams());
  const std::vector<FrameSet> rest = ReadAll(*p);
  const Played first_pass = ByIndex(pass);
  ASSERT_GE(rest.size(), pass.size() - 5);
  ASSERT_LE(rest.size(), pass.size() - 3);
  EXPECT_LE(rest.front().Find(StreamType::kDepth)->index, 6);  // 5, or 6 when depth ran ahead
  for (const FrameSet& set : rest) {
    for (const Frame& f : set.frames) {
      EXPECT_GE(f.index, 5);
      auto it = first_pass.find({f.stream, f.index});
      if (it != first_pass.end()) EXPECT_EQ(cv::norm(f.Mat(), it->second, cv::NORM_INF), 0.0);
    }
  }
  // Beyond the end: the recording just ends. (The same file, open twice: two independent players.)
  std::unique_ptr<Device> past = OpenDevice("openni2://" + file.path + "?speed=0&start_frame=1000");
  past->Start(ThreeStreams());
  EXPECT_FALSE(past->Read(3.0).has_value());
}

TEST(Openni2Playback, MirrorsRecordedFramesInSoftware) {
  TempFile file("mirror");
  const std::vector<std::int64_t> live = Record(file.path, 4);
  std::unique_ptr<Device> plain = OpenDevice("openni2://" + file.path + "?speed=0");
  plain->Start(ThreeStreams());
  const std::optional<FrameSet> a = plain->Read(3.0);
  plain->Close();
  std::unique_ptr<Device> p = OpenDevice("openni2://" + file.path + "?speed=0");
  StartOptions o = ThreeStreams();
  o.mirror = true;
  p->Start(o);
  const std::optional<FrameSet> b = p->Read(3.0);
  ASSERT_TRUE(a && b);
  for (const Frame& f : b->frames) {
    const std::int64_t i = LiveIndexOf(*a->Find(f.stream), live);
    ASSERT_GE(i, 0);
    EXPECT_EQ(test::CompareWithScene(f, test::Full(320, 240, true), i, ModeFormat(f.stream)), "")
        << StreamName(f.stream);
  }
}

TEST(Openni2Playback, ErrorsNameTheFileAndTheProblem) {
  try {
    OpenDevice("openni2:///no/such/file.oni");
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/file.oni"), std::string::npos) << e.what();
  }
  EXPECT_THROW(OpenDevice("openni2:///no/such/file.oni?sped=0"), InvalidArgument);
  EXPECT_THROW(OpenDevice("openni2:///no/such/file.oni?start_frame=-1"), InvalidArgument);

  std::unique_ptr<Device> d = OpenDevice(kVcam);
  EXPECT_THROW(d->StartRecording("/tmp/x.oni"), InvalidArgument);  // not started
  d->Start(ThreeStreams());
  EXPECT_THROW(d->StartRecording("/no/such/dir/x.oni"), DeviceError);
  EXPECT_TRUE(d->Read(2.0).has_value());  // still fine
  d->StopRecording();                     // nothing to stop: a no-op

  TempFile file("errors");
  d->StartRecording(file.path);
  EXPECT_THROW(d->StartRecording(file.path), InvalidArgument);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(d->Read(2.0).has_value());
  d->Stop();  // stops the recording too, after the streams
  std::unique_ptr<Device> p = OpenDevice("openni2://" + file.path + "?speed=0");
  StartOptions o = ThreeStreams();
  o.registration = true;
  EXPECT_THROW(p->Start(o), DeviceError);
}

}  // namespace
}  // namespace stereorig
