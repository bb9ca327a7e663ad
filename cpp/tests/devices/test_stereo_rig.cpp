// stereo:// pairing two recordings whose timestamps are known: matched pairs, skew, unpaired frames, errors.
#include <gtest/gtest.h>

#include <filesystem>

#include "devices/frames.h"
#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"
#include "stereorig/devices/recording.h"

namespace stereorig {
namespace {

namespace fs = std::filesystem;

// A colour recording of frames with the given timestamps; pixel (0, 0) holds the frame number.
void WriteSide(const fs::path& dir, const std::vector<double>& stamps) {
  fs::remove_all(dir);
  DirectoryRecorder rec(dir.string());
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    std::uint8_t* px;
    Frame c = devices::AllocateFrame(StreamType::kColor, PixelFormat::kRgb888, 16, 12, &px);
    px[0] = static_cast<std::uint8_t>(i);
    c.index = static_cast<std::int64_t>(i);
    c.timestamp = stamps[i];
    c.host_time = 50.0 + stamps[i];
    FrameSet set;
    set.frames = {c};
    rec.Write(set);
  }
  rec.Close();
}

TEST(StereoRig, PairsByTimestampAndDropsTheUnmatched) {
  const fs::path base = fs::temp_directory_path() / ("stereorig_rig_" + std::to_string(::getpid()));
  const double p = 1.0 / 30;
  // Right: 2 ms late, misses left frame 3, and has an extra early frame.
  WriteSide(base / "left", {0, p, 2 * p, 3 * p, 4 * p, 5 * p});
  WriteSide(base / "right", {-0.5 * p, 0.002, p + 0.002, 2 * p + 0.002, 4 * p + 0.002, 5 * p + 0.002});
  auto rig = OpenDevice("stereo://", {{"left", "playback://" + (base / "left").string() + "?speed=0"},
                                      {"right", "playback://" + (base / "right").string() + "?speed=0"}});
  EXPECT_EQ(rig->Info().backend, "stereo");
  rig->Start({});
  std::vector<std::pair<int, int>> pairs;
  while (auto set = rig->Read(2.0)) {
    const Frame* l = set->Find(StreamType::kColor, 0);
    const Frame* r = set->Find(StreamType::kColor, 1);
    ASSERT_TRUE(l && r);
    EXPECT_NEAR(set->skew, 0.002, 1e-9);
    pairs.emplace_back(l->data.get()[0], r->data.get()[0]);
  }
  // Left 0..5 pair with right 1, 2, 3, -, 4, 5 (right 0 is too early, left 3 has no partner).
  EXPECT_EQ(pairs, (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 3}, {4, 4}, {5, 5}}));
  EXPECT_EQ(rig->Stats().unpaired, 2);
  rig->Close();
  fs::remove_all(base);
}

TEST(StereoRig, RecordedPairsPlayBackAsPairs) {
  const fs::path base = fs::temp_directory_path() / ("stereorig_rigrec_" + std::to_string(::getpid()));
  const double p = 1.0 / 30;
  WriteSide(base / "left", {0, p, 2 * p});
  WriteSide(base / "right", {0.001, p + 0.001, 2 * p + 0.001});
  {
    auto rig = OpenDevice("stereo://", {{"left", "playback://" + (base / "left").string() + "?speed=0"},
                                        {"right", "playback://" + (base / "right").string() + "?speed=0"}});
    rig->Start({});
    DirectoryRecorder rec((base / "rig").string());
    while (auto set = rig->Read(2.0)) rec.Write(*set);
    rec.Close();
    EXPECT_EQ(rec.sets_written(), 3);
  }
  EXPECT_TRUE(fs::is_directory(base / "rig" / "color_1"));  // the right camera keeps its own folder
  auto player = OpenDevice("playback://" + (base / "rig").string() + "?speed=0");
  ASSERT_EQ(player->Info().streams.size(), 1u);
  EXPECT_NEAR(player->Info().streams[0].default_mode.fps, 30.0, 0.01);
  player->Start({});
  int n = 0;
  while (auto set = player->Read(2.0)) {
    const Frame* l = set->Find(StreamType::kColor, 0);
    const Frame* r = set->Find(StreamType::kColor, 1);
    ASSERT_TRUE(l && r);
    EXPECT_EQ(l->data.get()[0], n);
    EXPECT_EQ(r->data.get()[0], n);
    EXPECT_NEAR(set->skew, 0.001, 1e-9);
    ++n;
  }
  EXPECT_EQ(n, 3);
  fs::remove_all(base);
}

TEST(StereoRig, BadArguments) {
  EXPECT_THROW(OpenDevice("stereo://"), InvalidArgument);  // no left / right
  EXPECT_THROW(OpenDevice("stereo://", {{"left", "playback:///nope"}, {"right", "playback:///nope"}}), DeviceError);
  EXPECT_THROW(OpenDevice("stereo://", {{"left", "x://"}, {"right", "y://"}, {"clock", "wall"}}), InvalidArgument);
}

}  // namespace
}  // namespace stereorig
