// The freenect:// backend through the real libfreenect API, replayed by Debian's fakenect from dump folders
// that fakenect_dump_writer.h synthesizes from a known scene. CMake runs every test in its own process with
// LD_LIBRARY_PATH=/usr/lib/<triplet>/fakenect; each test writes its dump and sets FAKENECT_PATH before it
// opens the device (fakenect reads the variable on its first freenect_process_events, and plays one dump
// per process).
#include <gtest/gtest.h>

#include <libfreenect.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string>

#include "fakenect_dump_writer.h"
#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"

namespace stereorig {
namespace {

using fakenect_test::DumpWriter;
using fakenect_test::kHeight;
using fakenect_test::kTicksPerSecond;
using fakenect_test::kWidth;

// The dump writer's `a` records must have the layout of the struct fakenect copies them into.
static_assert(sizeof(freenect_raw_tilt_state) == 12, "fakenect_dump_writer.h writes 12-byte tilt records");

void UseDump(const std::string& dir) { ASSERT_EQ(setenv("FAKENECT_PATH", dir.c_str(), 1), 0); }

std::string StandardDump(const std::string& tag, int sets) {
  DumpWriter w(fakenect_test::MakeTempDir(tag));
  w.StandardSets(sets);
  w.Finish();
  return w.dir();
}

StartOptions DepthAndColor(std::optional<PixelFormat> depth_format = std::nullopt) {
  StartOptions o;
  ModeRequest depth;
  depth.format = depth_format;
  o.streams[StreamType::kDepth] = depth;
  o.streams[StreamType::kColor] = ModeRequest{};
  return o;
}

template <typename Fn>
std::string DeviceErrorOf(Fn fn) {
  try {
    fn();
  } catch (const DeviceError& e) {
    return e.what();
  }
  return "(no DeviceError)";
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void ExpectDepthRaw(const Frame& f, int k) {
  ASSERT_EQ(f.format, PixelFormat::kDepthRaw11);
  ASSERT_EQ(f.width, kWidth);
  ASSERT_EQ(f.height, kHeight);
  const std::vector<std::uint16_t> expected = fakenect_test::SceneRaw(k);
  const cv::Mat m = f.Mat();
  int wrong = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) wrong += m.at<std::uint16_t>(y, x) != expected[y * kWidth + x];
  EXPECT_EQ(wrong, 0) << "depth frame " << k;
}

void ExpectRgb(const Frame& f, int k) {
  ASSERT_EQ(f.format, PixelFormat::kRgb888);
  ASSERT_EQ(f.width, kWidth);
  ASSERT_EQ(f.height, kHeight);
  ASSERT_EQ(f.stride, static_cast<std::size_t>(kWidth * 3));
  const cv::Mat m = f.Mat();
  int wrong = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      std::uint8_t rgb[3];
      fakenect_test::ScenePixel(x, y, k, rgb);
      const cv::Vec3b p = m.at<cv::Vec3b>(y, x);
      wrong += p[0] != rgb[0] || p[1] != rgb[1] || p[2] != rgb[2];
    }
  EXPECT_EQ(wrong, 0) << "colour frame " << k;
}

TEST(Freenect, RunsAgainstFakenect) {
  // Every other test relies on this process having loaded fakenect instead of the real libfreenect.
  bool found = false;
  for (const BackendInfo& b : Backends())
    if (b.scheme == "freenect") {
      found = true;
      EXPECT_TRUE(b.available);
      EXPECT_TRUE(Contains(b.detail, "fakenect")) << b.detail;
    }
  EXPECT_TRUE(found);
}

TEST(Freenect, ListsTheDumpAsOneKinect) {
  UseDump(StandardDump("list", 2));
  int kinects = 0;
  for (const DeviceInfo& d : ListDevices()) {
    if (d.backend != "freenect") continue;
    ++kinects;
    EXPECT_EQ(d.uri, "freenect://0");
    const StreamInfo* depth = d.Find(StreamType::kDepth);
    const StreamInfo* color = d.Find(StreamType::kColor);
    ASSERT_TRUE(depth && color);
    EXPECT_EQ(d.Find(StreamType::kIr), nullptr);  // fakenect offers no IR mode
    ASSERT_EQ(depth->modes.size(), 2u);
    EXPECT_EQ(depth->modes[0], (VideoMode{640, 480, 30, PixelFormat::kDepth1mm}));
    EXPECT_EQ(depth->modes[1], (VideoMode{640, 480, 30, PixelFormat::kDepthRaw11}));
    EXPECT_EQ(depth->default_mode, depth->modes[0]);
    ASSERT_EQ(color->modes.size(), 1u);
    EXPECT_EQ(color->modes[0], (VideoMode{640, 480, 30, PixelFormat::kRgb888}));
  }
  EXPECT_EQ(kinects, 1);
}

TEST(Freenect, NoFakenectPathIsNoDevice) {
  unsetenv("FAKENECT_PATH");
  for (const DeviceInfo& d : ListDevices()) EXPECT_NE(d.backend, "freenect");
  const std::string error = DeviceErrorOf([] { OpenDevice("freenect://"); });
  EXPECT_TRUE(Contains(error, "freenect://0")) << error;
  EXPECT_TRUE(Contains(error, "FAKENECT_PATH")) << error;
}

TEST(Freenect, EmptyOrMissingDumpIsNoDevice) {
  DumpWriter empty(fakenect_test::MakeTempDir("empty"));
  empty.Finish();
  UseDump(empty.dir());
  std::string error = DeviceErrorOf([] { OpenDevice("freenect://0"); });
  EXPECT_TRUE(Contains(error, "freenect://0: no device")) << error;
  UseDump(fakenect_test::MakeTempDir("noindex"));
  error = DeviceErrorOf([] { OpenDevice("freenect://0"); });
  EXPECT_TRUE(Contains(error, "INDEX.txt")) << error;
  UseDump(StandardDump("index1", 1));
  error = DeviceErrorOf([] { OpenDevice("freenect://1"); });
  EXPECT_TRUE(Contains(error, "freenect://1: no device")) << error;
}

TEST(Freenect, BrokenDumpIsDeviceErrorNotExit) {
  // fakenect itself would exit(1) or read out of bounds on these; the backend refuses them up front.
  DumpWriter missing(fakenect_test::MakeTempDir("missing"));
  missing.StandardSets(1);
  missing.IndexLine(DumpWriter::FileName('d', 2.0, 5000000, "pgm"));
  missing.Finish();
  UseDump(missing.dir());
  std::string error = DeviceErrorOf([] { OpenDevice("freenect://0"); });
  EXPECT_TRUE(Contains(error, "d-2.000000-5000000.pgm")) << error;

  DumpWriter shorter(fakenect_test::MakeTempDir("short"));
  shorter.Depth(1.0, 100, std::vector<std::uint16_t>(640 * 100, 500));  // 100 rows instead of 480
  shorter.Finish();
  UseDump(shorter.dir());
  error = DeviceErrorOf([] { OpenDevice("freenect://0"); });
  EXPECT_TRUE(Contains(error, "bytes of pixels")) << error;
}

TEST(Freenect, DepthRawCodesExact) {
  UseDump(StandardDump("raw", 3));
  auto device = OpenDevice("freenect://0?depth_format=depth_raw11");
  EXPECT_EQ(device->Info().Find(StreamType::kDepth)->default_mode.format, PixelFormat::kDepthRaw11);
  device->Start(StartOptions{});  // default: depth (raw11 by the option) + colour
  for (int k = 0; k < 3; ++k) {
    std::optional<FrameSet> set = device->Read(2.0);
    ASSERT_TRUE(set);
    const Frame* depth = set->Find(StreamType::kDepth);
    ASSERT_TRUE(depth);
    ExpectDepthRaw(*depth, k);
  }
  const auto modes = device->ActiveModes();
  EXPECT_EQ(modes.at(StreamType::kDepth), (VideoMode{640, 480, 30, PixelFormat::kDepthRaw11}));
}

TEST(Freenect, DepthMillimetresWithinQuantization) {
  UseDump(StandardDump("mm", 2));
  auto device = OpenDevice("freenect://0");
  device->Start(DepthAndColor());
  for (int k = 0; k < 2; ++k) {
    std::optional<FrameSet> set = device->Read(2.0);
    ASSERT_TRUE(set);
    const Frame* depth = set->Find(StreamType::kDepth);
    ASSERT_TRUE(depth);
    ASSERT_EQ(depth->format, PixelFormat::kDepth1mm);
    const cv::Mat m = depth->Mat();
    double worst_excess = -1e9;
    int holes_wrong = 0;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) {
        const double truth = fakenect_test::SceneDepthMm(x, y, k);
        const double got = m.at<std::uint16_t>(y, x);
        if (truth == 0) {
          holes_wrong += got != 0;  // raw 2047 -> 0 mm
        } else {
          worst_excess = std::max(worst_excess, std::abs(got - truth) - fakenect_test::QuantizationBoundMm(truth));
        }
      }
    EXPECT_EQ(holes_wrong, 0);
    EXPECT_LE(worst_excess, 0.0) << "frame " << k << ": a pixel is off by more than half a code step";
    // The box (1200 mm) and the wall at x = 600 (2300 mm) specifically.
    EXPECT_NEAR(m.at<std::uint16_t>(200, 300 + 8 * k), 1200.0, fakenect_test::QuantizationBoundMm(1200));
    EXPECT_NEAR(m.at<std::uint16_t>(100, 600), 2300.0, fakenect_test::QuantizationBoundMm(2300));
  }
}

TEST(Freenect, ColourExactTimestampsAndIndices) {
  const std::uint32_t first_ts = 123456789;
  DumpWriter w(fakenect_test::MakeTempDir("rgb"));
  w.StandardSets(5, first_ts);
  w.Finish();
  UseDump(w.dir());
  auto device = OpenDevice("freenect://0");
  device->Start(DepthAndColor(PixelFormat::kDepthRaw11));
  const double start = MonotonicSeconds();
  for (int k = 0; k < 5; ++k) {
    std::optional<FrameSet> set = device->Read(2.0);
    ASSERT_TRUE(set);
    EXPECT_EQ(set->index, k);
    const Frame* depth = set->Find(StreamType::kDepth);
    const Frame* color = set->Find(StreamType::kColor);
    ASSERT_TRUE(depth && color);
    ExpectRgb(*color, k);
    ExpectDepthRaw(*depth, k);
    EXPECT_EQ(depth->index, k);
    EXPECT_EQ(color->index, k);
    const double ts = first_ts + static_cast<double>(k) * DumpWriter::kTicksPerFrame;
    EXPECT_DOUBLE_EQ(depth->timestamp, ts / kTicksPerSecond);
    EXPECT_DOUBLE_EQ(color->timestamp, (ts + 1000) / kTicksPerSecond);
    EXPECT_GE(color->host_time, start);
    EXPECT_LE(color->host_time, MonotonicSeconds());
  }
  const DeviceStats stats = device->Stats();
  EXPECT_EQ(stats.frame_sets, 5);
  EXPECT_EQ(stats.dropped, 0);
}

TEST(Freenect, TimestampsUnwrapThe32BitClock) {
  // Four frames around the 2^32 wrap of the 60 MHz counter (every 71.6 s).
  const std::uint32_t first = 4294967295u - 3000000u;
  DumpWriter w(fakenect_test::MakeTempDir("wrap"));
  for (int i = 0; i < 4; ++i)
    w.Depth(1.0 + i / 30.0, first + static_cast<std::uint32_t>(i) * 2000000u, fakenect_test::SceneRaw(i));
  w.Finish();
  UseDump(w.dir());
  auto device = OpenDevice("freenect://0");
  StartOptions o;
  o.streams[StreamType::kDepth] = ModeRequest{};
  device->Start(o);
  for (int i = 0; i < 4; ++i) {
    std::optional<FrameSet> set = device->Read(2.0);
    ASSERT_TRUE(set);
    ASSERT_EQ(set->frames.size(), 1u);
    const double expected = (static_cast<double>(first) + i * 2000000.0) / kTicksPerSecond;  // no wrap back
    EXPECT_DOUBLE_EQ(set->frames[0].timestamp, expected) << i;
  }
}

TEST(Freenect, AccelerometerAndTiltFromTiltRecords) {
  DumpWriter w(fakenect_test::MakeTempDir("tilt"));
  w.Tilt(0.99, 0, 100, -819, 40, -30, TILT_STATUS_STOPPED);  // applied before the first frame set
  w.StandardSets(1, 1000000, 1.0);
  // After a 0.6 s pause: new values, then one more set.
  w.Tilt(1.6, 3000000, -5, 812, 7, 21, TILT_STATUS_MOVING);
  w.StandardSets(1, 5000000, 1.61, 1);
  w.Finish();
  UseDump(w.dir());
  auto device = OpenDevice("freenect://0");
  const double g = 9.80665, per_g = 819.0;
  device->Start(DepthAndColor());
  ASSERT_TRUE(device->Read(2.0));
  EXPECT_DOUBLE_EQ(device->GetControl("accel_x"), 100 / per_g * g);
  EXPECT_DOUBLE_EQ(device->GetControl("accel_y"), -819 / per_g * g);
  EXPECT_DOUBLE_EQ(device->GetControl("accel_z"), 40 / per_g * g);
  EXPECT_DOUBLE_EQ(device->GetControl("tilt_angle"), -15.0);
  EXPECT_DOUBLE_EQ(device->GetControl("tilt_status"), 0.0);
  ASSERT_TRUE(device->Read(2.0));
  EXPECT_DOUBLE_EQ(device->GetControl("accel_x"), -5 / per_g * g);
  EXPECT_DOUBLE_EQ(device->GetControl("accel_y"), 812 / per_g * g);
  EXPECT_DOUBLE_EQ(device->GetControl("accel_z"), 7 / per_g * g);
  EXPECT_DOUBLE_EQ(device->GetControl("tilt_angle"), 10.5);
  EXPECT_DOUBLE_EQ(device->GetControl("tilt_status"), 4.0);
}

TEST(Freenect, ControlsValidateAndSet) {
  UseDump(StandardDump("controls", 1));
  auto device = OpenDevice("freenect://0");
  std::set<std::string> names;
  for (const ControlInfo& c : device->Controls()) names.insert(c.name);
  EXPECT_EQ(names, (std::set<std::string>{"tilt_angle", "led", "accel_x", "accel_y", "accel_z", "tilt_status"}));
  EXPECT_TRUE(std::isnan(device->GetControl("led")));  // unknown until set
  device->SetControl("led", 4);
  EXPECT_EQ(device->GetControl("led"), 4.0);
  device->SetControl("tilt_angle", -20);  // accepted (fakenect ignores motor commands)
  EXPECT_THROW(device->SetControl("tilt_angle", 28), InvalidArgument);
  EXPECT_THROW(device->SetControl("led", 7), InvalidArgument);
  EXPECT_THROW(device->SetControl("led", 1.5), InvalidArgument);
  EXPECT_THROW(device->SetControl("accel_x", 0), InvalidArgument);
  EXPECT_THROW(device->GetControl("exposure"), InvalidArgument);
}

TEST(Freenect, EndOfDumpEndsTheRecording) {
  UseDump(StandardDump("end", 3));
  auto device = OpenDevice("freenect://0");
  device->Start(DepthAndColor());
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(device->Read(2.0)) << k;
  const double t0 = MonotonicSeconds();
  EXPECT_FALSE(device->Read(5.0));  // fakenect ran out of INDEX.txt lines: the recording ended
  EXPECT_FALSE(device->Read(5.0));
  EXPECT_LT(MonotonicSeconds() - t0, 1.0);  // promptly, not after the timeouts
  device->Stop();
  device->Stop();
  device->Close();
  // fakenect never rewinds its INDEX.txt: a reopened device is at the end of the same recording.
  auto again = OpenDevice("freenect://0");
  again->Start(DepthAndColor());
  EXPECT_FALSE(again->Read(5.0));
}

TEST(Freenect, TimeoutThenRecovers) {
  DumpWriter w(fakenect_test::MakeTempDir("timeout"));
  w.StandardSets(1, 1000000, 1.0);
  w.StandardSets(1, 80000000, 2.0, 1);  // one second later
  w.Finish();
  UseDump(w.dir());
  auto device = OpenDevice("freenect://0");
  device->Start(DepthAndColor());
  ASSERT_TRUE(device->Read(2.0));
  const std::string error = DeviceErrorOf([&] { device->Read(0.2); });
  EXPECT_TRUE(Contains(error, "freenect://0")) << error;
  EXPECT_TRUE(Contains(error, "timeout")) << error;
  std::optional<FrameSet> set = device->Read(3.0);  // still usable
  ASSERT_TRUE(set);
  ExpectRgb(*set->Find(StreamType::kColor), 1);
}

TEST(Freenect, ReopenContinuesThePlayback) {
  UseDump(StandardDump("reopen", 4));
  {
    auto device = OpenDevice("freenect://0");
    device->Start(DepthAndColor());
    for (int k = 0; k < 2; ++k) ExpectRgb(*device->Read(2.0)->Find(StreamType::kColor), k);
    // A second open of the single fakenect device while this one is open is refused, not shared.
    EXPECT_TRUE(Contains(DeviceErrorOf([] { OpenDevice("freenect://0"); }), "already open"));
  }  // destructor: stop + close
  auto device = OpenDevice("freenect://0");
  device->Start(DepthAndColor());
  // The dump replays from where the first device stopped; a set whose depth frame the first device had
  // consumed before it stopped may be incomplete, so look for frame sets 2 or 3.
  std::optional<FrameSet> set = device->Read(2.0);
  ASSERT_TRUE(set);
  const Frame* color = set->Find(StreamType::kColor);
  const double k = (color->timestamp * kTicksPerSecond - 1000000 - 1000) / DumpWriter::kTicksPerFrame;
  EXPECT_TRUE(k == 2 || k == 3) << k;
  ExpectRgb(*color, static_cast<int>(k));
  EXPECT_EQ(set->index, 0);  // frame sets count from Start
}

TEST(Freenect, FramesKeepTheirBuffers) {
  UseDump(StandardDump("zerocopy", 6));
  auto device = OpenDevice("freenect://0");
  device->Start(DepthAndColor(PixelFormat::kDepthRaw11));
  std::vector<FrameSet> held;
  for (int k = 0; k < 6; ++k) held.push_back(*device->Read(2.0));
  device->Close();
  std::set<const std::uint8_t*> buffers;
  for (int k = 0; k < 6; ++k) {
    // Frames read earlier still show their own image after later frames arrived and the device closed.
    ExpectRgb(*held[k].Find(StreamType::kColor), k);
    ExpectDepthRaw(*held[k].Find(StreamType::kDepth), k);
    buffers.insert(held[k].Find(StreamType::kColor)->data.get());
    buffers.insert(held[k].Find(StreamType::kDepth)->data.get());
  }
  EXPECT_EQ(buffers.size(), 12u);
}

TEST(Freenect, UnsupportedRequestsAreDeviceErrors) {
  UseDump(StandardDump("unsupported", 1));
  auto device = OpenDevice("freenect://0");
  StartOptions both;
  both.streams[StreamType::kColor] = ModeRequest{};
  both.streams[StreamType::kIr] = ModeRequest{};
  EXPECT_TRUE(Contains(DeviceErrorOf([&] { device->Start(both); }), "cannot stream color and ir at once"));
  StartOptions ir;
  ir.streams[StreamType::kIr] = ModeRequest{};
  EXPECT_TRUE(Contains(DeviceErrorOf([&] { device->Start(ir); }), "no ir stream"));
  StartOptions big;
  big.streams[StreamType::kColor] = ModeRequest{1280, 1024, 0, std::nullopt};
  const std::string big_error = DeviceErrorOf([&] { device->Start(big); });
  EXPECT_TRUE(Contains(big_error, "640x480@30 rgb888")) << big_error;  // lists what is offered
  StartOptions reg = DepthAndColor();
  reg.registration = true;
  EXPECT_TRUE(Contains(DeviceErrorOf([&] { device->Start(reg); }), "FREENECT_DEPTH_REGISTERED"));
  StartOptions mirror = DepthAndColor();
  mirror.mirror = true;
  EXPECT_TRUE(Contains(DeviceErrorOf([&] { device->Start(mirror); }), "freenect_set_flag"));
  EXPECT_THROW(OpenDevice("freenect://0?depth_fromat=depth_raw11"), InvalidArgument);
  EXPECT_THROW(OpenDevice("freenect://0?depth_format=depth_100um"), InvalidArgument);
  EXPECT_FALSE(device->IsStreaming());
  device->Start(DepthAndColor());  // still startable after the refusals
  EXPECT_TRUE(device->Read(2.0));
}

TEST(Freenect, NominalIntrinsics) {
  UseDump(StandardDump("intrinsics", 1));
  auto device = OpenDevice("freenect://0");
  const CameraModel depth = device->Intrinsics(StreamType::kDepth);
  EXPECT_EQ(depth.width(), 640);
  EXPECT_EQ(depth.height(), 480);
  EXPECT_NEAR(depth.fx(), 120.0 / (2 * 0.1042), 1e-9);  // zero-plane defaults: 575.8 px
  EXPECT_NEAR(depth.fy(), depth.fx(), 1e-12);
  EXPECT_DOUBLE_EQ(depth.cx(), 319.5);
  EXPECT_DOUBLE_EQ(depth.cy(), 239.5);
  const CameraModel color = device->Intrinsics(StreamType::kColor);
  EXPECT_DOUBLE_EQ(color.fx(), 525.0);
  EXPECT_DOUBLE_EQ(color.cx(), 319.5);
  EXPECT_THROW(device->Intrinsics(StreamType::kIr), DeviceError);
}

TEST(Freenect, OneDumpPerProcess) {
  UseDump(StandardDump("first", 2));
  {
    auto device = OpenDevice("freenect://0");
    device->Start(DepthAndColor());
    ASSERT_TRUE(device->Read(2.0));
  }
  UseDump(StandardDump("second", 2));
  const std::string error = DeviceErrorOf([] { OpenDevice("freenect://0"); });
  EXPECT_TRUE(Contains(error, "one dump per process")) << error;
}

}  // namespace
}  // namespace stereorig
