// Calibration-file I/O: exact round trips in every format, files checked by cv::FileStorage itself,
// Debian's OpenCV sample files, format detection, one FormatError per kind of malformed input, and a
// byte-mutation loop that only lets FormatError escape.
#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "stereorig/camera/io.h"
#include "stereorig/core/error.h"

#ifndef STEREORIG_OPENCV_DATA
#define STEREORIG_OPENCV_DATA "/usr/share/doc/opencv-doc/examples/data"
#endif

namespace stereorig {
namespace {

namespace fs = std::filesystem;

// ---- helpers ------------------------------------------------------------------------------------------

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("stereorig_test_io_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string p = Path(name);
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  static std::string Read(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }

  fs::path dir_;
};

// The FormatError message of f(); records a failure if f throws something else or nothing.
std::string FormatErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const FormatError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected FormatError, got another exception: " << e.what();
    return "";
  } catch (...) {
    ADD_FAILURE() << "expected FormatError, got a non-std exception";
    return "";
  }
  ADD_FAILURE() << "expected FormatError, nothing was thrown";
  return "";
}

#define EXPECT_FORMAT_ERROR(stmt, ...)                                                                      \
  do {                                                                                                      \
    const std::string msg_ = FormatErrorOf([&] { stmt; });                                                  \
    for (const char* part_ : {__VA_ARGS__})                                                                 \
      EXPECT_NE(msg_.find(part_), std::string::npos) << "message '" << msg_ << "' lacks '" << part_ << "'"; \
  } while (0)

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const std::size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << "test bug: '" << from << "' not in the text";
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

// Ugly doubles: 17 significant digits matter for each of them.
CameraModel SampleCamera(ModelId model, int seed = 0) {
  const double s = 1.0 + seed / 7.0;
  std::vector<double> p{535.91573396163199 * s, 536.12345678901234 * s, 342.28315473308373 + seed / 3.0,
                        235.57082909788173 - seed / 9.0};
  const std::vector<double> d{-0.26637260909660682,
                              -0.038588898922304653,
                              0.0017831947042852964,
                              -0.00028122100441115472,
                              0.23839153080878486,
                              1.0 / 3.0,
                              -2.0 / 7.0,
                              1e-17};
  if (model == ModelId::kEquidistant) {
    p.insert(p.end(), {0.1 / 3.0, -0.0123456789012345678, 1e-5 / 3.0, -2.5e-7});
  } else {
    for (int i = 0; i < NumDistortion(model); ++i) p.push_back(d[static_cast<std::size_t>(i)] * s);
  }
  return CameraModel(model, 640 + seed, 480 + 2 * seed, p);
}

const ModelId kAllModels[] = {ModelId::kPinhole, ModelId::kPlumbBob, ModelId::kRationalPolynomial,
                              ModelId::kEquidistant};

Rigid3d SampleTransform(int seed = 0) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -1.0 / 3.0, 0.9 + seed).normalized();
  return Rigid3d(Eigen::AngleAxisd(0.0123456789 + seed / 10.0, axis).toRotationMatrix(),
                 Eigen::Vector3d(-0.12045678901234567, 0.00123456789 / 3.0, -0.0007 * (seed + 1)));
}

StereoRectification SampleRectification() {
  StereoRectification r;
  r.R1 = Eigen::AngleAxisd(0.01 / 3.0, Eigen::Vector3d(0, 1, 0)).toRotationMatrix();
  r.R2 = Eigen::AngleAxisd(-0.02 / 3.0, Eigen::Vector3d(1, 0, 0)).toRotationMatrix();
  r.P1 << 500.0 / 3.0, 0, 320.5, 0, 0, 500.0 / 3.0, 240.25, 0, 0, 0, 1, 0;
  r.P2 = r.P1;
  r.P2(0, 3) = -60.123456789012345;
  r.Q << 1, 0, 0, -320.5, 0, 1, 0, -240.25, 0, 0, 0, 500.0 / 3.0, 0, 0, 1.0 / 0.12045678901234567, 0;
  return r;
}

CameraModel WithExtras(CameraModel cam) {
  cam.set_rectification(Eigen::AngleAxisd(0.01 / 3.0, Eigen::Vector3d(0, 1, 0)).toRotationMatrix());
  Matrix34d P;
  P << 500.0 / 3.0, 0, 320.5, -60.123456789012345, 0, 500.0 / 3.0, 240.25, 0, 0, 0, 1, 0;
  cam.set_projection(P);
  return cam;
}

void ExpectSameCalibration(const Calibration& a, const Calibration& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    EXPECT_TRUE(a.cameras[i] == b.cameras[i]) << "camera " << i << " differs";
    EXPECT_EQ(a.cameras[i].params(), b.cameras[i].params()) << "camera " << i;
  }
  ASSERT_EQ(a.cam_from_prev.size(), b.cam_from_prev.size());
  for (std::size_t i = 0; i < a.cam_from_prev.size(); ++i) {
    EXPECT_TRUE(a.cam_from_prev[i].R == b.cam_from_prev[i].R) << "R " << i;
    EXPECT_TRUE(a.cam_from_prev[i].t == b.cam_from_prev[i].t) << "t " << i;
  }
  ASSERT_EQ(a.rectification.has_value(), b.rectification.has_value());
  if (a.rectification) EXPECT_TRUE(*a.rectification == *b.rectification);
}

Eigen::MatrixXd CvToEigen(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  Eigen::MatrixXd out(d.rows, d.cols);
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c) out(r, c) = d.at<double>(r, c);
  return out;
}

const char kRosSample[] = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [ 429.73184,    0.     ,  306.24243,
           0.     ,  429.37154,  242.93221,
           0.     ,    0.     ,    1.     ]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.313482, 0.081434, 0.000934, 0.000165, 0.000000]
rectification_matrix:
  rows: 3
  cols: 3
  data: [ 1.,  0.,  0.,
          0.,  1.,  0.,
          0.,  0.,  1.]
projection_matrix:
  rows: 3
  cols: 4
  data: [ 345.19226,    0.     ,  305.34744,    0.     ,
            0.     ,  387.63513,  243.59244,    0.     ,
            0.     ,    0.     ,    1.     ,    0.     ]
)";

const char kKalibrSample[] = R"(cam0:
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  distortion_model: radtan
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
cam1:
  T_cn_cnm1:
  - [1.0, 0.0, 0.0, -0.11]
  - [0.0, 0.0, -1.0, 0.002]
  - [0.0, 1.0, 0.0, 0.0007]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [0.1, -0.02, 0.003, -0.0004]
  distortion_model: equidistant
  intrinsics: [457.587, 456.134, 379.999, 255.238]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
)";

// ---- names ---------------------------------------------------------------------------------------------

TEST(IoNames, ParseAndName) {
  EXPECT_EQ(ParseCalibrationFormat("ros"), CalibrationFormat::kRos);
  EXPECT_EQ(ParseCalibrationFormat("OpenCV"), CalibrationFormat::kOpenCV);
  EXPECT_EQ(ParseCalibrationFormat("kalibr"), CalibrationFormat::kKalibr);
  EXPECT_EQ(ParseCalibrationFormat("auto"), CalibrationFormat::kAuto);
  for (CalibrationFormat f :
       {CalibrationFormat::kAuto, CalibrationFormat::kRos, CalibrationFormat::kOpenCV, CalibrationFormat::kKalibr})
    EXPECT_EQ(ParseCalibrationFormat(CalibrationFormatName(f)), f);
  try {
    ParseCalibrationFormat("matlab", "--format");
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("--format"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("matlab"), std::string::npos);
  }
}

// ---- ROS ---------------------------------------------------------------------------------------------------

TEST_F(IoTest, RosRoundTripEveryModel) {
  for (ModelId model : kAllModels) {
    for (bool extras : {false, true}) {
      CameraModel cam = SampleCamera(model, 3);
      cam.name = "left";
      if (extras) cam = WithExtras(cam);
      const std::string p = Path(std::string("cam_") + ModelName(model) + (extras ? "_x" : "") + ".yaml");
      SaveCamera(cam, p);  // auto: one camera -> ROS
      EXPECT_EQ(DetectCalibrationFormat(p), CalibrationFormat::kRos);
      const Calibration calib = LoadCalibration(p);
      EXPECT_EQ(calib.format, CalibrationFormat::kRos);
      ASSERT_EQ(calib.cameras.size(), 1u);
      EXPECT_TRUE(calib.cameras[0] == cam) << ModelName(model) << " extras " << extras << "\n" << Read(p);
      EXPECT_EQ(calib.cameras[0].has_projection(), extras);
      EXPECT_TRUE(LoadCamera(p) == cam);
    }
  }
}

TEST_F(IoTest, RosFileLayout) {
  CameraModel pin = SampleCamera(ModelId::kPinhole);
  const std::string p = Path("pinhole.yaml");
  SaveCamera(pin, p, CalibrationFormat::kRos);
  const std::string text = Read(p);
  // Pinhole is written like ROS's "no distortion": plumb_bob with an empty coefficient list.
  EXPECT_NE(text.find("distortion_model: plumb_bob"), std::string::npos) << text;
  EXPECT_NE(text.find("cols: 0"), std::string::npos) << text;
  EXPECT_NE(text.find("data: ["), std::string::npos) << text;  // flow lists like ROS
  for (const char* key : {"image_width:", "image_height:", "camera_name:", "camera_matrix:", "distortion_coefficients:",
                          "rectification_matrix:", "projection_matrix:"})
    EXPECT_NE(text.find(key), std::string::npos) << key;

  SaveCamera(SampleCamera(ModelId::kEquidistant), p, CalibrationFormat::kRos);
  EXPECT_NE(Read(p).find("distortion_model: equidistant"), std::string::npos);
}

TEST_F(IoTest, RosReadsRosStyleFile) {
  const std::string p = Write("ost.yaml", kRosSample);
  const CameraModel cam = LoadCamera(p);
  EXPECT_EQ(cam.model(), ModelId::kPlumbBob);
  EXPECT_EQ(cam.width(), 640);
  EXPECT_EQ(cam.height(), 480);
  EXPECT_EQ(cam.name, "narrow_stereo");
  EXPECT_EQ(cam.fx(), 429.73184);
  EXPECT_EQ(cam.fy(), 429.37154);
  EXPECT_EQ(cam.cx(), 306.24243);
  EXPECT_EQ(cam.cy(), 242.93221);
  EXPECT_EQ(cam.dist(), (std::vector<double>{-0.313482, 0.081434, 0.000934, 0.000165, 0.0}));
  EXPECT_TRUE(cam.rectification() == Eigen::Matrix3d::Identity());
  ASSERT_TRUE(cam.has_projection());
  EXPECT_EQ(cam.projection()(0, 0), 345.19226);
  EXPECT_EQ(cam.projection()(1, 2), 243.59244);
}

TEST_F(IoTest, RosDistortionVariants) {
  // fisheye alias, 4-coefficient plumb_bob (padded), missing model (plumb_bob), empty (pinhole).
  std::string t = Replace(kRosSample, "distortion_model: plumb_bob", "distortion_model: fisheye");
  t = Replace(t, "cols: 5\n  data: [-0.313482, 0.081434, 0.000934, 0.000165, 0.000000]",
              "cols: 4\n  data: [-0.313482, 0.081434, 0.000934, 0.000165]");
  EXPECT_EQ(LoadCamera(Write("fisheye.yaml", t)).model(), ModelId::kEquidistant);

  t = Replace(kRosSample, "cols: 5\n  data: [-0.313482, 0.081434, 0.000934, 0.000165, 0.000000]",
              "cols: 4\n  data: [-0.313482, 0.081434, 0.000934, 0.000165]");
  CameraModel cam = LoadCamera(Write("pb4.yaml", t));
  EXPECT_EQ(cam.model(), ModelId::kPlumbBob);
  EXPECT_EQ(cam.dist(), (std::vector<double>{-0.313482, 0.081434, 0.000934, 0.000165, 0.0}));

  t = Replace(kRosSample, "distortion_model: plumb_bob\n", "");
  EXPECT_EQ(LoadCamera(Write("nomodel.yaml", t)).model(), ModelId::kPlumbBob);

  t = Replace(kRosSample, "cols: 5\n  data: [-0.313482, 0.081434, 0.000934, 0.000165, 0.000000]",
              "cols: 0\n  data: []");
  EXPECT_EQ(LoadCamera(Write("empty.yaml", t)).model(), ModelId::kPinhole);
  t = Replace(t, "distortion_model: plumb_bob", "distortion_model: \"\"");
  EXPECT_EQ(LoadCamera(Write("empty2.yaml", t)).model(), ModelId::kPinhole);

  t = Replace(kRosSample, "distortion_model: plumb_bob", "distortion_model: pinhole");
  t = Replace(t, "[-0.313482, 0.081434, 0.000934, 0.000165, 0.000000]", "[0, 0, 0, 0, 0]");
  EXPECT_EQ(LoadCamera(Write("pinhole.yaml", t)).model(), ModelId::kPinhole);
}

TEST_F(IoTest, RosCannotHoldStereo) {
  Calibration calib;
  calib.cameras = {SampleCamera(ModelId::kPlumbBob), SampleCamera(ModelId::kPlumbBob, 1)};
  EXPECT_FORMAT_ERROR(SaveCalibration(calib, Path("s.yaml"), CalibrationFormat::kRos), "s.yaml", "one camera");
  calib.cameras.resize(1);
  calib.cam_from_prev = {SampleTransform()};
  EXPECT_FORMAT_ERROR(SaveCalibration(calib, Path("s.yaml"), CalibrationFormat::kRos), "cam_from_prev");
}

// ---- OpenCV ------------------------------------------------------------------------------------------------

TEST_F(IoTest, OpenCVSingleCameraRoundTripEveryModel) {
  for (const char* ext : {".yml", ".xml", ".json"}) {
    for (ModelId model : kAllModels) {
      for (bool extras : {false, true}) {
        CameraModel cam = SampleCamera(model, 2);
        if (extras) {
          cam = WithExtras(cam);
          cam.name = "left camera";
        }
        const std::string p = Path(std::string("cv_") + ModelName(model) + (extras ? "_x" : "") + ext);
        SaveCamera(cam, p, CalibrationFormat::kOpenCV);
        EXPECT_EQ(DetectCalibrationFormat(p), CalibrationFormat::kOpenCV) << p;
        const Calibration calib = LoadCalibration(p);
        EXPECT_EQ(calib.format, CalibrationFormat::kOpenCV);
        ASSERT_EQ(calib.cameras.size(), 1u) << p;
        EXPECT_TRUE(calib.cameras[0] == cam) << p << "\n" << Read(p);
      }
    }
  }
}

TEST_F(IoTest, OpenCVStereoRoundTrip) {
  for (const char* ext : {".yml", ".xml", ".json"}) {
    Calibration calib;
    calib.cameras = {SampleCamera(ModelId::kRationalPolynomial, 1), SampleCamera(ModelId::kRationalPolynomial, 1)};
    calib.cam_from_prev = {SampleTransform()};
    calib.rectification = SampleRectification();
    std::string p = Path(std::string("stereo") + ext);
    SaveCalibration(calib, p);  // auto: stereo -> OpenCV
    EXPECT_EQ(DetectCalibrationFormat(p), CalibrationFormat::kOpenCV);
    ExpectSameCalibration(LoadCalibration(p), calib);

    // Cameras that differ in model, size and name, with per-camera ROS extras.
    calib.cameras = {SampleCamera(ModelId::kEquidistant, 1), WithExtras(SampleCamera(ModelId::kPinhole, 4))};
    calib.cameras[0].name = "left";
    p = Path(std::string("mixed") + ext);
    SaveCalibration(calib, p, CalibrationFormat::kOpenCV);
    ExpectSameCalibration(LoadCalibration(p), calib);
    EXPECT_TRUE(LoadCamera(p, 1) == calib.cameras[1]);

    // intrinsics.yml-like (no extrinsics) and extrinsics.yml-like (no cameras).
    Calibration intr;
    intr.cameras = calib.cameras;
    p = Path(std::string("intrinsics") + ext);
    SaveCalibration(intr, p, CalibrationFormat::kOpenCV);
    ExpectSameCalibration(LoadCalibration(p), intr);

    Calibration extr;
    extr.cam_from_prev = calib.cam_from_prev;
    extr.rectification = calib.rectification;
    p = Path(std::string("extrinsics") + ext);
    SaveCalibration(extr, p, CalibrationFormat::kOpenCV);
    ExpectSameCalibration(LoadCalibration(p), extr);
    EXPECT_FORMAT_ERROR(LoadCamera(p), "no camera 0");
  }
}

TEST_F(IoTest, OpenCVFilesAreReadByFileStorage) {
  Calibration calib;
  calib.cameras = {SampleCamera(ModelId::kPlumbBob, 1), SampleCamera(ModelId::kPlumbBob, 5)};
  calib.cam_from_prev = {SampleTransform(2)};
  calib.rectification = SampleRectification();
  for (const char* ext : {".yml", ".xml"}) {
    const std::string p = Path(std::string("stereo") + ext);
    SaveCalibration(calib, p, CalibrationFormat::kOpenCV);
    cv::FileStorage fs(p, cv::FileStorage::READ);
    ASSERT_TRUE(fs.isOpened());
    cv::Mat M1, D1, M2, D2, R, T, E, F, R1, P2, Q;
    fs["M1"] >> M1;
    fs["D1"] >> D1;
    fs["M2"] >> M2;
    fs["D2"] >> D2;
    fs["R"] >> R;
    fs["T"] >> T;
    fs["E"] >> E;
    fs["F"] >> F;
    fs["R1"] >> R1;
    fs["P2"] >> P2;
    fs["Q"] >> Q;
    EXPECT_EQ(static_cast<int>(fs["image_width1"]), 641);  // the two sizes differ: suffixed keys
    EXPECT_EQ(static_cast<int>(fs["image_height2"]), 490);
    // Exact values: %.16e keeps every bit.
    EXPECT_TRUE(CvToEigen(M1) == calib.cameras[0].K());
    EXPECT_TRUE(CvToEigen(M2) == calib.cameras[1].K());
    ASSERT_EQ(D1.total(), 5u);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(D1.at<double>(i), calib.cameras[0].dist()[static_cast<std::size_t>(i)]);
    EXPECT_TRUE(CvToEigen(R) == calib.cam_from_prev[0].R);
    EXPECT_TRUE(CvToEigen(T) == Eigen::MatrixXd(calib.cam_from_prev[0].t));
    EXPECT_TRUE(CvToEigen(R1) == calib.rectification->R1);
    EXPECT_TRUE(CvToEigen(P2) == calib.rectification->P2);
    EXPECT_TRUE(CvToEigen(Q) == calib.rectification->Q);
    // E = [T]x R, and F satisfies the epipolar constraint on a point seen by both cameras.
    const Eigen::Vector3d t = calib.cam_from_prev[0].t;
    Eigen::Matrix3d tx;
    tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
    EXPECT_LT((CvToEigen(E) - tx * calib.cam_from_prev[0].R).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::Vector3d X(0.3, -0.2, 2.5);
    Eigen::Vector3d x1 = calib.cameras[0].K() * X, x2 = calib.cameras[1].K() * (calib.cam_from_prev[0] * X);
    x1 /= x1.z();
    x2 /= x2.z();
    const Eigen::Matrix3d Fe = CvToEigen(F);
    EXPECT_NEAR(Fe(2, 2), 1.0, 1e-12);
    EXPECT_NEAR(x2.dot(Fe * x1), 0.0, 1e-9);
  }
  // The single-camera layout: calibration.cpp's keys and shapes.
  const CameraModel cam = SampleCamera(ModelId::kRationalPolynomial, 3);
  const std::string p = Path("camera.yml");
  SaveCamera(cam, p, CalibrationFormat::kOpenCV);
  EXPECT_EQ(Read(p).rfind("%YAML:1.0", 0), 0u);
  cv::FileStorage fs(p, cv::FileStorage::READ);
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  EXPECT_EQ(static_cast<int>(fs["image_width"]), cam.width());
  EXPECT_EQ(static_cast<int>(fs["image_height"]), cam.height());
  EXPECT_TRUE(CvToEigen(K) == cam.K());
  EXPECT_EQ(D.rows, 8);
  EXPECT_EQ(D.cols, 1);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(D.at<double>(i), cam.dist()[static_cast<std::size_t>(i)]);
}

TEST_F(IoTest, CameraNamesRoundTrip) {
  // (A camera named "null" does not survive OpenCV YAML: FileStorage writes it unquoted.)
  const char* names[] = {"left cam", "a:b",      "x\"y", "#1",  " spaced ", "123",    "\xc3\xbcn\xc3\xaf",
                         "a\\b",     "<t>&amp;", "it's", "[x]", "{y}",      "- dash", "true",
                         "~",        "a,b"};
  for (const char* ext : {".yaml", ".yml", ".xml", ".json"}) {
    for (const char* name : names) {
      CameraModel cam = SampleCamera(ModelId::kPlumbBob);
      cam.name = name;
      const std::string p = Path(std::string("named") + ext);
      SaveCamera(cam, p, std::string(ext) == ".yaml" ? CalibrationFormat::kRos : CalibrationFormat::kOpenCV);
      EXPECT_EQ(LoadCamera(p).name, cam.name) << ext << "\n" << Read(p);
    }
  }
}

// Files written by cv::FileStorage directly, the way calibration.cpp / stereo_calib.cpp do, with the keys
// we ignore (strings, flags, per-view float matrices, 2-channel point lists).
TEST_F(IoTest, OpenCVReadsFileStorageOutput) {
  for (const char* ext : {".yml", ".xml", ".json"}) {
    const CameraModel ref = SampleCamera(ModelId::kRationalPolynomial, 2);
    const std::string p = Path(std::string("calibration") + ext);
    {
      cv::FileStorage fs(p, cv::FileStorage::WRITE);
      ASSERT_TRUE(fs.isOpened());
      fs << "calibration_time" << "Wed 08 Dec 2021 05:13:09 PM";
      fs << "nframes" << 13 << "image_width" << ref.width() << "image_height" << ref.height();
      fs << "board_width" << 9 << "square_size" << 0.025 << "flags" << 16384;
      cv::Mat K(3, 3, CV_64F), D(8, 1, CV_64F);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) K.at<double>(r, c) = ref.K()(r, c);
      for (int i = 0; i < 8; ++i) D.at<double>(i) = ref.dist()[static_cast<std::size_t>(i)];
      fs << "camera_matrix" << K << "distortion_coefficients" << D;
      fs << "avg_reprojection_error" << 0.39;
      fs << "per_view_reprojection_errors" << cv::Mat(cv::Mat::ones(13, 1, CV_32F) * 0.25);
      fs << "extrinsic_parameters" << cv::Mat(cv::Mat::zeros(13, 6, CV_64F));
      fs << "image_points" << cv::Mat(cv::Mat::zeros(13, 54, CV_32FC2));
      fs << "grid" << "[" << 1 << 2 << "]" << "nested" << "{" << "a" << 1 << "}";
    }
    EXPECT_EQ(DetectCalibrationFormat(p), CalibrationFormat::kOpenCV) << ext;
    EXPECT_TRUE(LoadCamera(p) == ref) << ext << "\n" << Read(p);

    const std::string ps = Path(std::string("stereo") + ext);
    const Rigid3d T = SampleTransform(1);
    {
      cv::FileStorage fs(ps, cv::FileStorage::WRITE);
      cv::Mat M(3, 3, CV_64F), D(1, 5, CV_64F), R(3, 3, CV_64F), t(3, 1, CV_64F);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) M.at<double>(r, c) = ref.K()(r, c), R.at<double>(r, c) = T.R(r, c);
        t.at<double>(r) = T.t(r);
      }
      for (int i = 0; i < 5; ++i) D.at<double>(i) = 0.01 * (i + 1);
      fs << "M1" << M << "D1" << D << "M2" << M << "D2" << D;
      fs << "R" << R << "T" << t;
    }
    const Calibration c = LoadCalibration(ps);
    ASSERT_EQ(c.cameras.size(), 2u);
    EXPECT_EQ(c.cameras[1].K(), ref.K());
    EXPECT_EQ(c.cameras[1].dist(), (std::vector<double>{0.01, 0.02, 0.03, 0.04, 0.05}));
    ASSERT_EQ(c.cam_from_prev.size(), 1u);
    EXPECT_TRUE(c.cam_from_prev[0].R == T.R);
    EXPECT_TRUE(c.cam_from_prev[0].t == T.t);
  }
}

TEST_F(IoTest, OpenCVDebianSampleFiles) {
  const std::string left = std::string(STEREORIG_OPENCV_DATA) + "/left_intrinsics.yml";
  const std::string intr = std::string(STEREORIG_OPENCV_DATA) + "/intrinsics.yml";
  const std::string list = std::string(STEREORIG_OPENCV_DATA) + "/calibration.yml";
  if (!fs::exists(left) || !fs::exists(intr)) GTEST_SKIP() << "opencv-doc sample data not installed";

  EXPECT_EQ(DetectCalibrationFormat(left), CalibrationFormat::kOpenCV);
  const CameraModel cam = LoadCamera(left);
  EXPECT_EQ(cam.model(), ModelId::kPlumbBob);
  EXPECT_EQ(cam.width(), 640);
  EXPECT_EQ(cam.height(), 480);
  EXPECT_EQ(cam.fx(), 5.3591573396163199e+02);
  EXPECT_EQ(cam.fy(), 5.3591573396163199e+02);
  EXPECT_EQ(cam.cx(), 3.4228315473308373e+02);
  EXPECT_EQ(cam.cy(), 2.3557082909788173e+02);
  EXPECT_EQ(cam.dist(), (std::vector<double>{-2.6637260909660682e-01, -3.8588898922304653e-02, 1.7831947042852964e-03,
                                             -2.8122100441115472e-04, 2.3839153080878486e-01}));
  {  // and the same as OpenCV reads them
    cv::FileStorage fs(left, cv::FileStorage::READ);
    cv::Mat K, D;
    fs["camera_matrix"] >> K;
    fs["distortion_coefficients"] >> D;
    EXPECT_TRUE(CvToEigen(K) == cam.K());
    for (int i = 0; i < 5; ++i) EXPECT_EQ(D.at<double>(i), cam.dist()[static_cast<std::size_t>(i)]);
  }

  const Calibration stereo = LoadCalibration(intr);
  ASSERT_EQ(stereo.cameras.size(), 2u);
  EXPECT_TRUE(stereo.cam_from_prev.empty());
  EXPECT_FALSE(stereo.rectification.has_value());
  EXPECT_EQ(stereo.cameras[0].width(), 0);  // intrinsics.yml has no image size
  EXPECT_EQ(stereo.cameras[0].model(), ModelId::kPlumbBob);
  EXPECT_EQ(stereo.cameras[0].fx(), 5.3480326845051309e+02);
  EXPECT_EQ(stereo.cameras[0].cx(), 3.3568643204394891e+02);
  EXPECT_EQ(stereo.cameras[1].cx(), 3.3455744527912015e+02);
  EXPECT_EQ(stereo.cameras[1].cy(), 2.4205324573376600e+02);
  EXPECT_EQ(stereo.cameras[0].dist()[0], 2.9589439552724328e-01);
  EXPECT_EQ(stereo.cameras[1].dist()[1], -1.1214173641213163e-01);
  EXPECT_TRUE(LoadCamera(intr, 1) == stereo.cameras[1]);
  EXPECT_FORMAT_ERROR(LoadCamera(intr, 2), "intrinsics.yml", "no camera 2");

  // calibration.yml is an image list, not a calibration: a clear FormatError.
  if (fs::exists(list)) EXPECT_FORMAT_ERROR(LoadCalibration(list), "calibration.yml", "no calibration found");

  const std::string aruco = std::string(STEREORIG_OPENCV_DATA) + "/../aruco/tutorial_camera_params.yml";
  if (fs::exists(aruco)) {
    const CameraModel a = LoadCamera(aruco);
    EXPECT_EQ(a.fx(), 628.158);
    EXPECT_EQ(a.width(), 0);
  }
}

TEST_F(IoTest, OpenCVVariantsAndAliases) {
  // stereo_calib.cpp-style extrinsics with R as a Rodrigues vector; no %YAML header; XML without prolog.
  const std::string noheader =
      "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
      "  data: [500., 0., 320., 0., 510., 240., 0., 0., 1.]\n"
      "distortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 4\n  dt: f\n  data: [0.5, 0.25, 0., 0.]\n";
  std::string p = Write("noheader.yml", noheader);
  EXPECT_EQ(DetectCalibrationFormat(p), CalibrationFormat::kOpenCV);
  CameraModel cam = LoadCamera(p);
  EXPECT_EQ(cam.model(), ModelId::kPlumbBob);
  EXPECT_EQ(cam.fy(), 510.0);
  EXPECT_EQ(cam.dist(), (std::vector<double>{0.5, 0.25, 0, 0, 0}));

  p = Write("tutorial.xml",
            "<?xml version=\"1.0\"?>\n<opencv_storage>\n"
            "<image_Width>752</image_Width>\n<image_Height>480</image_Height>\n"
            "<Camera_Matrix type_id=\"opencv-matrix\"><rows>3</rows><cols>3</cols><dt>d</dt>\n"
            "<data>400. 0. 376. 0. 401. 240. 0. 0. 1.</data></Camera_Matrix>\n"
            "<Distortion_Coefficients type_id=\"opencv-matrix\"><rows>8</rows><cols>1</cols><dt>d</dt>\n"
            "<data>0.1 0.01 0. 0. 0.001 0.2 0.02 0.002</data></Distortion_Coefficients>\n</opencv_storage>\n");
  cam = LoadCamera(p);
  EXPECT_EQ(cam.model(), ModelId::kRationalPolynomial);
  EXPECT_EQ(cam.width(), 752);

  p = Write("noprolog.xml",
            "<opencv_storage>\n"
            "<R type_id=\"opencv-matrix\"><rows>3</rows><cols>1</cols><dt>d</dt><data>0. 0. 0.</data></R>\n"
            "<T type_id=\"opencv-matrix\"><rows>3</rows><cols>1</cols><dt>d</dt><data>-0.1 0. 0.</data></T>\n"
            "</opencv_storage>\n");
  EXPECT_EQ(DetectCalibrationFormat(p), CalibrationFormat::kOpenCV);
  Calibration extr = LoadCalibration(p);
  ASSERT_EQ(extr.cam_from_prev.size(), 1u);
  EXPECT_TRUE(extr.cam_from_prev[0].R == Eigen::Matrix3d::Identity());
  EXPECT_EQ(extr.cam_from_prev[0].t.x(), -0.1);

  // 14 coefficients with zero thin prism / tilt terms -> rational_polynomial.
  p = Write("c14.yml",
            "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
            "  data: [500., 0., 320., 0., 510., 240., 0., 0., 1.]\n"
            "distortion_coefficients: !!opencv-matrix\n  rows: 14\n  cols: 1\n  dt: d\n"
            "  data: [0.1, 0.2, 0.0, 0.0, 0.3, 0.4, 0.5, 0.6, 0., 0., 0., 0., 0., 0.]\n");
  cam = LoadCamera(p);
  EXPECT_EQ(cam.model(), ModelId::kRationalPolynomial);
  EXPECT_EQ(cam.dist(), (std::vector<double>{0.1, 0.2, 0, 0, 0.3, 0.4, 0.5, 0.6}));

  // An equidistant camera written without our distortion_model key reads as plumb_bob (OpenCV has no key).
  SaveCamera(SampleCamera(ModelId::kEquidistant), Path("eq.yml"), CalibrationFormat::kOpenCV);
  const std::string t = Replace(Read(Path("eq.yml")), "distortion_model: equidistant", "");
  EXPECT_EQ(LoadCamera(Write("eq2.yml", t)).model(), ModelId::kPlumbBob);
  EXPECT_EQ(LoadCamera(Write("eq3.yml", t + "distortion_model: fisheye\n")).model(), ModelId::kEquidistant);
}

TEST_F(IoTest, OpenCVSaveLimits) {
  Calibration calib;
  calib.cameras = {SampleCamera(ModelId::kPlumbBob), SampleCamera(ModelId::kPlumbBob, 1),
                   SampleCamera(ModelId::kPlumbBob, 2)};
  EXPECT_FORMAT_ERROR(SaveCalibration(calib, Path("three.yml"), CalibrationFormat::kOpenCV), "three.yml", "3 cameras");
  calib.cameras.resize(2);
  calib.cam_from_prev = {SampleTransform(), SampleTransform(1)};
  EXPECT_FORMAT_ERROR(SaveCalibration(calib, Path("chain.yml"), CalibrationFormat::kOpenCV), "cam_from_prev");
  EXPECT_FORMAT_ERROR(SaveCalibration(Calibration{}, Path("nothing.yml"), CalibrationFormat::kOpenCV), "nothing");
}

// ---- Kalibr -----------------------------------------------------------------------------------------------

TEST_F(IoTest, KalibrRoundTrip) {
  Calibration calib;
  for (int i = 0; i < 3; ++i) {
    const ModelId model = i == 0 ? ModelId::kPlumbBob : i == 1 ? ModelId::kEquidistant : ModelId::kPinhole;
    CameraModel cam = SampleCamera(model, i);
    if (model == ModelId::kPlumbBob) {
      std::vector<double> p = cam.params();
      p[8] = 0;  // radtan has no k3
      cam = CameraModel(model, cam.width(), cam.height(), p);
    }
    cam.name = "cam" + std::to_string(i);
    calib.cameras.push_back(cam);
  }
  calib.cam_from_prev = {SampleTransform(0), SampleTransform(1)};
  const std::string p = Path("camchain.yaml");
  SaveCalibration(calib, p);  // auto: 3 cameras -> Kalibr
  EXPECT_EQ(DetectCalibrationFormat(p), CalibrationFormat::kKalibr);
  const Calibration back = LoadCalibration(p);
  EXPECT_EQ(back.format, CalibrationFormat::kKalibr);
  ExpectSameCalibration(back, calib);

  // Every model Kalibr can hold, alone; names come back as camN.
  for (ModelId model : {ModelId::kPinhole, ModelId::kEquidistant}) {
    CameraModel cam = SampleCamera(model, 7);
    SaveCamera(cam, Path("one.yaml"), CalibrationFormat::kKalibr);
    const CameraModel loaded = LoadCamera(Path("one.yaml"));
    EXPECT_EQ(loaded.name, "cam0");
    cam.name = "cam0";
    EXPECT_TRUE(loaded == cam);
  }
  // Two cameras without extrinsics.
  Calibration pair;
  pair.cameras = {calib.cameras[0], calib.cameras[1]};
  SaveCalibration(pair, Path("pair.yaml"), CalibrationFormat::kKalibr);
  ExpectSameCalibration(LoadCalibration(Path("pair.yaml")), pair);
}

TEST_F(IoTest, KalibrReadsKalibrStyleFile) {
  const std::string p = Write("camchain.yaml", kKalibrSample);
  EXPECT_EQ(DetectCalibrationFormat(p), CalibrationFormat::kKalibr);
  const Calibration c = LoadCalibration(p);
  ASSERT_EQ(c.cameras.size(), 2u);
  EXPECT_EQ(c.cameras[0].model(), ModelId::kPlumbBob);
  EXPECT_EQ(c.cameras[0].dist(), (std::vector<double>{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.0}));
  EXPECT_EQ(c.cameras[0].fx(), 458.654);
  EXPECT_EQ(c.cameras[0].cy(), 248.375);
  EXPECT_EQ(c.cameras[0].width(), 752);
  EXPECT_EQ(c.cameras[0].name, "cam0");
  EXPECT_EQ(c.cameras[1].model(), ModelId::kEquidistant);
  EXPECT_EQ(c.cameras[1].name, "cam1");
  ASSERT_EQ(c.cam_from_prev.size(), 1u);
  EXPECT_EQ(c.cam_from_prev[0].t, Eigen::Vector3d(-0.11, 0.002, 0.0007));
  EXPECT_EQ(c.cam_from_prev[0].R(1, 2), -1.0);
}

TEST_F(IoTest, KalibrCannotHoldK3) {
  EXPECT_FORMAT_ERROR(SaveCamera(SampleCamera(ModelId::kPlumbBob), Path("k3.yaml"), CalibrationFormat::kKalibr),
                      "k3.yaml", "cam0", "Kalibr's radtan has no k3");
  EXPECT_FORMAT_ERROR(
      SaveCamera(SampleCamera(ModelId::kRationalPolynomial), Path("rat.yaml"), CalibrationFormat::kKalibr), "rat.yaml",
      "Kalibr's radtan has no k3");
  Calibration calib;
  calib.cameras = {SampleCamera(ModelId::kPinhole), SampleCamera(ModelId::kPinhole)};
  calib.cam_from_prev = {SampleTransform(), SampleTransform()};
  EXPECT_FORMAT_ERROR(SaveCalibration(calib, Path("chain.yaml"), CalibrationFormat::kKalibr), "cam_from_prev");
}

// ---- detection ------------------------------------------------------------------------------------------

TEST_F(IoTest, Detection) {
  EXPECT_EQ(DetectCalibrationFormat(Write("a.yaml", kRosSample)), CalibrationFormat::kRos);
  EXPECT_EQ(DetectCalibrationFormat(Write("b.yaml", kKalibrSample)), CalibrationFormat::kKalibr);
  EXPECT_EQ(DetectCalibrationFormat(Write("c.yml", "%YAML:1.0\n---\nM1: !!opencv-matrix\n  rows: 1\n")),
            CalibrationFormat::kOpenCV);
  EXPECT_EQ(DetectCalibrationFormat(Write("d.xml", "<?xml version=\"1.0\"?>\n<opencv_storage></opencv_storage>\n")),
            CalibrationFormat::kOpenCV);
  // # comments and leading blank lines before a ROS file
  EXPECT_EQ(DetectCalibrationFormat(Write("e.yaml", std::string("# ost\n\n") + kRosSample)), CalibrationFormat::kRos);
  EXPECT_FORMAT_ERROR(DetectCalibrationFormat(Write("f.yaml", "foo: 1\nbar: [1, 2]\n")), "f.yaml", "unrecognized");
  EXPECT_FORMAT_ERROR(DetectCalibrationFormat(Path("missing.yaml")), "missing.yaml", "cannot open");
}

// ---- malformed input -----------------------------------------------------------------------------------

TEST_F(IoTest, MalformedCommon) {
  EXPECT_FORMAT_ERROR(LoadCalibration(Path("missing.yaml")), "missing.yaml", "cannot open");
  EXPECT_FORMAT_ERROR(LoadCalibration(dir_.string()), "is a directory");
  EXPECT_FORMAT_ERROR(LoadCalibration(Write("empty.yaml", "")), "empty.yaml", "empty");
  EXPECT_FORMAT_ERROR(LoadCalibration(Write("blank.yaml", "  \n\n")), "empty");
  EXPECT_FORMAT_ERROR(LoadCalibration(Write("comment.yaml", "# nothing\n")), "empty");
  EXPECT_FORMAT_ERROR(LoadCalibration(Write("list.yaml", "- 1\n- 2\n")), "list.yaml", "not a mapping");
  EXPECT_FORMAT_ERROR(LoadCalibration(Write("scalar.yaml", "hello\n")), "not a mapping");
  EXPECT_FORMAT_ERROR(LoadCalibration(Write("syntax.yaml", "a: [1, 2\nb: }\n")), "syntax.yaml", "YAML");
  EXPECT_FORMAT_ERROR(LoadCalibration(Write("nul.yaml", std::string("image_width: 6\0"
                                                                    "40\n",
                                                                    17))),
                      "NUL");
  EXPECT_FORMAT_ERROR(LoadCalibration(Write("bin.yaml", "\x89PNG\r\n\x1a\n\xff\xfe")), "bin.yaml");
  try {  // a file-system fault: DeviceError (Python OSError), as from every writer
    SaveCamera(SampleCamera(ModelId::kPinhole), Path("no/such/dir/x.yaml"));
    ADD_FAILURE() << "no error";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

TEST_F(IoTest, MalformedRos) {
  const std::string good = kRosSample;
  auto load = [&](const std::string& text) { LoadCalibration(Write("camera.yaml", text)); };
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_width: 640\n", "")), "camera.yaml: image_width: missing");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_height: 480", "image_height:")), "image_height", "missing");
  EXPECT_FORMAT_ERROR(
      load(Replace(good, "camera_matrix:\n  rows: 3\n  cols: 3\n", "camera_matri:\n  rows: 3\n  cols: 3\n")),
      "camera_matrix", "missing");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_width: 640", "image_width: abc")), "image_width",
                      "expected an integer");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_width: 640", "image_width: \"640\"")), "image_width", "quoted");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_width: 640", "image_width: 640.5")), "image_width");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_width: 640", "image_width: [640]")), "image_width");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_width: 640", "image_width: -640")), "image_width", ">= 0");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_height: 480", "image_height: 99999999999")), "image_height");
  EXPECT_FORMAT_ERROR(load(Replace(good, "429.73184,    0.     ,  306.24243", "x, 0, 306.24243")),
                      "camera_matrix.data[0]", "expected a number");
  EXPECT_FORMAT_ERROR(load(Replace(good, "429.73184,    0.     ,  306.24243", "429.73184, 0, \"306\"")),
                      "camera_matrix.data[2]");
  EXPECT_FORMAT_ERROR(load(Replace(good, "429.73184,    0.     ,  306.24243", "[1], 0, 306.24243")),
                      "camera_matrix.data[0]");
  EXPECT_FORMAT_ERROR(load(Replace(good, "data: [ 429.73184,    0.     ,  306.24243,\n", "data: [ ")),
                      "camera.yaml: camera_matrix: expected 9 values (rows 3, cols 3), got 6");
  EXPECT_FORMAT_ERROR(load(Replace(Replace(good, "data: [ 429.73184,    0.     ,  306.24243,\n", "data: [ "),
                                   "rows: 3\n  cols: 3\n  data: [ ", "rows: 2\n  cols: 3\n  data: [ ")),
                      "camera_matrix", "expected a 3x3 matrix, got 2x3");
  EXPECT_FORMAT_ERROR(load(Replace(good, "rows: 3\n  cols: 3\n  data: [ 429", "rows: three\n  cols: 3\n  data: [ 429")),
                      "camera_matrix.rows");
  EXPECT_FORMAT_ERROR(load(Replace(good, "rows: 3\n  cols: 3\n  data: [ 429", "cols: 3\n  data: [ 429")),
                      "camera_matrix", "rows");
  EXPECT_FORMAT_ERROR(load(Replace(good, "camera_matrix:\n  rows: 3", "camera_matrix: [1, 2]\nx:\n  rows: 3")),
                      "camera_matrix", "mapping");
  EXPECT_FORMAT_ERROR(load(Replace(good, "distortion_model: plumb_bob", "distortion_model: brown")), "distortion_model",
                      "unknown distortion model 'brown'");
  EXPECT_FORMAT_ERROR(load(Replace(good, "distortion_model: plumb_bob", "distortion_model: equidistant")),
                      "distortion_coefficients", "4 coefficients");
  EXPECT_FORMAT_ERROR(load(Replace(good, "distortion_model: plumb_bob", "distortion_model: rational_polynomial")),
                      "distortion_coefficients", "8 coefficients");
  EXPECT_FORMAT_ERROR(load(Replace(good, "cols: 5\n  data: [-0.313482, 0.081434, 0.000934, 0.000165, 0.000000]",
                                   "cols: 6\n  data: [-0.313482, 0.081434, 0.000934, 0.000165, 0.0, 1.0]")),
                      "distortion_coefficients", "at most 5");
  for (const char* bad : {".nan", ".inf", "-.Inf", "nan", "inf", "1e999"})
    EXPECT_FORMAT_ERROR(load(Replace(good, "429.73184,    0.     ,  306.24243", std::string(bad) + ", 0, 306.24243")),
                        "camera_matrix.data[0]");
  EXPECT_FORMAT_ERROR(load(Replace(good, "-0.313482", ".nan")), "distortion_coefficients.data[0]", "not finite");
  EXPECT_FORMAT_ERROR(load(Replace(good, "429.73184,    0.     ,  306.24243", "0, 0, 306.24243")), "camera_matrix",
                      "focal lengths must be positive");
  EXPECT_FORMAT_ERROR(load(Replace(good, "429.73184,    0.     ,  306.24243", "-429.7, 0, 306.24243")), "camera_matrix",
                      "focal lengths must be positive");
  EXPECT_FORMAT_ERROR(load(Replace(good, "429.73184,    0.     ,  306.24243", "429.73184, 0.5, 306.24243")),
                      "camera_matrix", "skew");
  EXPECT_FORMAT_ERROR(load(Replace(good, "0.     ,    0.     ,    1.     ]", "0.     ,    0.     ,    2.     ]")),
                      "camera_matrix", "[0, 0, 1]");
  EXPECT_FORMAT_ERROR(load(Replace(good, "rows: 3\n  cols: 4", "rows: 4\n  cols: 3")), "projection_matrix", "3x4");
  EXPECT_FORMAT_ERROR(load(Replace(good, "rectification_matrix:\n  rows: 3", "rectification_matrix:\n  rows: 1")),
                      "rectification_matrix", "expected 3 values");
  EXPECT_FORMAT_ERROR(load(Replace(good, "camera_name: narrow_stereo", "camera_name: {a: 1}")), "camera_name");
  // Truncated files: inside a key, inside the first and the last data list. (A YAML file cut exactly
  // between two optional keys is a valid file: nothing can tell.)
  for (std::size_t cut : {std::size_t{5}, good.find("image_height") + 6, good.find("data: [") + 12,
                          good.find("distortion_coefficients") + 10, good.rfind("data: [") + 12, good.size() - 4})
    EXPECT_FORMAT_ERROR(load(good.substr(0, cut)), "camera.yaml");
}

TEST_F(IoTest, MalformedOpenCV) {
  SaveCamera(SampleCamera(ModelId::kPlumbBob), Path("good.yml"), CalibrationFormat::kOpenCV);
  const std::string good = Read(Path("good.yml"));
  auto load = [&](const std::string& text) { LoadCalibration(Write("camera.yml", text)); };
  // Pieces of the written file to edit.
  const std::size_t k = good.find("camera_matrix:");
  const std::size_t d = good.find("distortion_coefficients:");
  const std::size_t m = good.find("distortion_model:");
  ASSERT_TRUE(k != std::string::npos && d != std::string::npos && m != std::string::npos);
  const std::string head = good.substr(0, k), kblock = good.substr(k, d - k), dblock = good.substr(d, m - d);

  EXPECT_FORMAT_ERROR(load(head + dblock), "camera_matrix", "missing");
  EXPECT_FORMAT_ERROR(load(head + kblock), "camera.yml: distortion_coefficients: missing");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_width: 640", "image_width: abc")), "image_width",
                      "expected an integer");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_width: 640", "image_width: -640")), "image_width", ">= 0");
  EXPECT_FORMAT_ERROR(load(Replace(good, "image_height: 480\n", "")), "image_height", "missing");
  EXPECT_FORMAT_ERROR(load(Replace(good, "rows: 3\n   cols: 3", "rows: 2\n   cols: 3")), "camera_matrix",
                      "expected 6 values");
  EXPECT_FORMAT_ERROR(load(Replace(good, "rows: 3\n   cols: 3", "rows: 3\n   cols: x")), "camera_matrix.cols");
  EXPECT_FORMAT_ERROR(load(Replace(good, "dt: d", "dt: 3d")), "camera_matrix.dt");
  EXPECT_FORMAT_ERROR(load(Replace(good, "data: [ 5.3", "data: [ abc, 5.3")), "camera_matrix");
  EXPECT_FORMAT_ERROR(load(Replace(good, "data: [ 5.3", "data: [ .nan, 5.3")), "camera_matrix");
  EXPECT_FORMAT_ERROR(load(Replace(good, "data: [ 5.3", "data: [ -5.3")), "camera_matrix", "focal lengths");
  EXPECT_FORMAT_ERROR(load(Replace(good, "distortion_model: plumb_bob", "distortion_model: brown")), "distortion_model",
                      "unknown distortion model");
  EXPECT_FORMAT_ERROR(load(Replace(good, "distortion_model: plumb_bob", "distortion_model: 5")), "distortion_model",
                      "string");
  EXPECT_FORMAT_ERROR(load(Replace(good, "distortion_model: plumb_bob", "distortion_model: equidistant")),
                      "distortion_coefficients", "4 coefficients");
  EXPECT_FORMAT_ERROR(load(Replace(good, "camera_matrix: !!opencv-matrix", "camera_matrix: 12\nxx: !!opencv-matrix")),
                      "camera_matrix", "expected a matrix");

  const std::string kvals = "[500., 0., 320., 0., 510., 240., 0., 0., 1.]";
  auto with_dist = [&](int n, const std::string& values) {
    return "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: " + kvals +
           "\ndistortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: " + std::to_string(n) +
           "\n  dt: d\n  data: [" + values + "]\n";
  };
  EXPECT_FORMAT_ERROR(load(with_dist(12, "0.1, 0.2, 0., 0., 0.3, 0., 0., 0., 0.01, 0., 0., 0.")),
                      "distortion_coefficients", "thin prism/tilted model not supported");
  EXPECT_FORMAT_ERROR(load(with_dist(14, "0.1, 0.2, 0., 0., 0.3, 0., 0., 0., 0., 0., 0., 0., 0.001, 0.")),
                      "thin prism/tilted model not supported");
  EXPECT_FORMAT_ERROR(load(with_dist(7, "0., 0., 0., 0., 0., 0., 0.")), "distortion_coefficients",
                      "expected 4, 5, 8, 12 or 14 coefficients, got 7");
  {
    std::string two_rows = with_dist(2, "0., 0., 0., 0.");
    two_rows = Replace(two_rows, "rows: 1\n  cols: 2", "rows: 2\n  cols: 2");
    EXPECT_FORMAT_ERROR(load(two_rows), "distortion_coefficients", "vector");
  }

  // Stereo: R without T, a non-rotation R, incomplete rectification, M2 without M1.
  Calibration calib;
  calib.cameras = {SampleCamera(ModelId::kPlumbBob), SampleCamera(ModelId::kPlumbBob, 1)};
  calib.cam_from_prev = {SampleTransform()};
  calib.rectification = SampleRectification();
  SaveCalibration(calib, Path("stereo.yml"), CalibrationFormat::kOpenCV);
  const std::string stereo = Read(Path("stereo.yml"));
  auto cut_key = [&](const std::string& text, const std::string& key) {
    const std::size_t a = text.find("\n" + key + ":");
    EXPECT_NE(a, std::string::npos) << key;
    const std::size_t b = text.find(": !!opencv-matrix", a + key.size() + 3);
    const std::size_t line = text.rfind('\n', b);
    return text.substr(0, a + 1) + text.substr(line + 1);
  };
  EXPECT_FORMAT_ERROR(load(cut_key(stereo, "T")), "camera.yml: T: missing");
  EXPECT_FORMAT_ERROR(load(cut_key(stereo, "Q")), "Q", "missing");
  EXPECT_FORMAT_ERROR(load(cut_key(stereo, "M1")), "M1", "missing");
  EXPECT_FORMAT_ERROR(load("%YAML:1.0\nR: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
                           "  data: [2., 0., 0., 0., 1., 0., 0., 0., 1.]\n"
                           "T: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [0.1, 0., 0.]\n"),
                      "camera.yml: R: not a rotation");
  EXPECT_FORMAT_ERROR(load("%YAML:1.0\nR: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
                           "  data: [1., 0., 0., 0., 1., 0., 0., 0., 1.]\n"
                           "T: !!opencv-matrix\n  rows: 2\n  cols: 1\n  dt: d\n  data: [0.1, 0.]\n"),
                      "camera.yml: T: expected 3 values");

  // XML problems.
  SaveCamera(SampleCamera(ModelId::kPlumbBob), Path("good.xml"), CalibrationFormat::kOpenCV);
  const std::string xml = Read(Path("good.xml"));
  auto load_xml = [&](const std::string& text) { LoadCalibration(Write("camera.xml", text)); };
  EXPECT_FORMAT_ERROR(load_xml(xml.substr(0, xml.size() / 2)), "camera.xml");
  EXPECT_FORMAT_ERROR(load_xml(Replace(xml, "<rows>3</rows>", "<rows>three</rows>")), "camera_matrix.rows");
  EXPECT_FORMAT_ERROR(load_xml(Replace(xml, "<image_width>640</image_width>", "<image_width>-1</image_width>")),
                      "image_width");
  EXPECT_FORMAT_ERROR(load_xml("<?xml version=\"1.0\"?>\n<opencv_storage>\n<x>1</x>\n</opencv_storage>\n"),
                      "no calibration found");
  // Truncated files: XML always (no closing root), YAML inside or after the matrices.
  for (std::size_t cut : {std::size_t{30}, xml.find("<data>") + 12, xml.size() / 2, xml.size() - 3})
    EXPECT_FORMAT_ERROR(load_xml(xml.substr(0, cut)), "camera.xml");
  for (std::size_t cut : {k + 10, good.find("data: [") + 20, d, d + 30, good.rfind("data: [") + 20, good.size() - 4})
    EXPECT_FORMAT_ERROR(load(good.substr(0, cut)), "camera.yml");
}

TEST_F(IoTest, MalformedKalibr) {
  const std::string good = kKalibrSample;
  auto load = [&](const std::string& text) { LoadCalibration(Write("camchain.yaml", text)); };
  EXPECT_FORMAT_ERROR(load(Replace(good, "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n", "")),
                      "camchain.yaml: cam0.intrinsics: missing");
  EXPECT_FORMAT_ERROR(load(Replace(good, "[458.654, 457.296, 367.215, 248.375]", "[458.654, 457.296, 367.215]")),
                      "cam0.intrinsics", "expected 4 values");
  EXPECT_FORMAT_ERROR(load(Replace(good, "[458.654, 457.296, 367.215, 248.375]", "[458.654, 457.296, abc, 248.375]")),
                      "cam0.intrinsics[2]", "expected a number");
  EXPECT_FORMAT_ERROR(load(Replace(good, "[458.654, 457.296, 367.215, 248.375]", "[0, 457.296, 367.215, 248.375]")),
                      "cam0.intrinsics", "focal");
  EXPECT_FORMAT_ERROR(load(Replace(good, "distortion_model: radtan", "distortion_model: fov")), "cam0.distortion_model",
                      "unsupported distortion model 'fov'");
  EXPECT_FORMAT_ERROR(load(Replace(good, "[-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]", "[-0.28, 0.07]")),
                      "cam0.distortion_coeffs", "radtan takes 4");
  EXPECT_FORMAT_ERROR(load(Replace(good, "camera_model: pinhole", "camera_model: omni")), "cam0.camera_model", "omni");
  EXPECT_FORMAT_ERROR(load(Replace(good, "resolution: [752, 480]", "resolution: [-752, 480]")), "cam0.resolution[0]",
                      ">= 0");
  EXPECT_FORMAT_ERROR(load(Replace(good, "resolution: [752, 480]", "resolution: 752")), "cam0.resolution");
  EXPECT_FORMAT_ERROR(load(Replace(good, "  - [0.0, 0.0, 0.0, 1.0]\n", "")), "cam1.T_cn_cnm1", "4x4");
  EXPECT_FORMAT_ERROR(load(Replace(good, "[0.0, 0.0, 0.0, 1.0]", "[0.0, 0.0, 1.0]")), "cam1.T_cn_cnm1[3]");
  EXPECT_FORMAT_ERROR(load(Replace(good, "[0.0, 0.0, 0.0, 1.0]", "[0.0, 0.0, 0.5, 1.0]")), "cam1.T_cn_cnm1",
                      "last row");
  EXPECT_FORMAT_ERROR(load(Replace(good, "[1.0, 0.0, 0.0, -0.11]", "[2.0, 0.0, 0.0, -0.11]")), "cam1.T_cn_cnm1",
                      "not a rotation");
  EXPECT_FORMAT_ERROR(load(Replace(good, "cam1:", "cam2:")), "cam1", "missing");
  EXPECT_FORMAT_ERROR(load(Replace(good, "cam0:\n", "cam0: 5\nfoo:\n")), "cam0", "mapping");
  EXPECT_FORMAT_ERROR(load(Replace(good, "- [1.0, 0.0, 0.0, -0.11]", "- [1.0, 0.0, 0.0, .inf]")),
                      "cam1.T_cn_cnm1[0][3]", "not finite");
  EXPECT_FORMAT_ERROR(
      load(good + "cam2:\n  camera_model: pinhole\n  intrinsics: [1, 1, 0, 0]\n  distortion_model: none\n"
                  "  distortion_coeffs: []\n  resolution: [1, 1]\n"),
      "cam2.T_cn_cnm1", "missing");
  for (std::size_t cut : {std::size_t{20}, good.find("intrinsics: [") + 16, good.find("T_cn_cnm1") + 30,
                          good.rfind("intrinsics: [") + 16, good.rfind("resolution: [") + 15})
    EXPECT_FORMAT_ERROR(load(good.substr(0, cut)), "camchain.yaml");
}

// ---- guards -------------------------------------------------------------------------------------------

TEST_F(IoTest, SizeAndNestingGuards) {
  {
    std::string big = std::string(kRosSample) + "# ";
    big.append((std::size_t{16} << 20) + 10 - big.size(), 'x');
    EXPECT_FORMAT_ERROR(LoadCalibration(Write("big.yaml", big)), "big.yaml", "16 MiB");
    big.replace(0, 9, "%YAML:1.0");
    EXPECT_FORMAT_ERROR(LoadCalibration(Write("big.yml", big)), "16 MiB");
  }
  for (int depth : {65, 1000, 200000}) {
    const std::string flow = "a: " + std::string(static_cast<std::size_t>(depth), '[') +
                             std::string(static_cast<std::size_t>(depth), ']') + "\n";
    EXPECT_FORMAT_ERROR(LoadCalibration(Write("flow.yaml", flow)), "flow.yaml", "nesting deeper than 64");
    EXPECT_FORMAT_ERROR(LoadCalibration(Write("flow.yml", "%YAML:1.0\n" + flow)), "nesting deeper than 64");
    EXPECT_FORMAT_ERROR(LoadCalibration(Write("brace.yaml", "a: " + std::string(static_cast<std::size_t>(depth), '{'))),
                        "nesting deeper than 64");
    std::string seq;
    for (int i = 0; i < depth; ++i) seq += "- ";
    EXPECT_FORMAT_ERROR(LoadCalibration(Write("seq.yaml", seq + "x\n")), "nesting deeper than 64");
    std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
    for (int i = 0; i < depth; ++i) xml += "<a>";
    EXPECT_FORMAT_ERROR(LoadCalibration(Write("deep.xml", xml)), "deep.xml", "nesting deeper than 64");
  }
  {  // indentation-nested block mappings
    std::string block;
    for (int i = 0; i < 100; ++i) block += std::string(static_cast<std::size_t>(i), ' ') + "k:\n";
    EXPECT_FORMAT_ERROR(LoadCalibration(Write("block.yaml", block)), "nesting deeper than 64");
  }
  // Brackets inside quotes and comments do not count; moderate real nesting is fine for the guard.
  std::string ok = std::string(kRosSample) + "note: '" + std::string(100, '[') + "'\n# " + std::string(100, '{') +
                   "\nextra: " + std::string(10, '[') + std::string(10, ']') + "\n";
  EXPECT_NO_THROW(LoadCalibration(Write("ok.yaml", ok)));
}

// ---- save dispatch -------------------------------------------------------------------------------------

TEST_F(IoTest, AutoFormatOnSave) {
  const CameraModel cam = SampleCamera(ModelId::kPlumbBob);
  SaveCamera(cam, Path("a.yaml"));
  EXPECT_EQ(DetectCalibrationFormat(Path("a.yaml")), CalibrationFormat::kRos);
  SaveCamera(cam, Path("a.XML"));
  EXPECT_EQ(Read(Path("a.XML")).rfind("<?xml", 0), 0u);
  SaveCamera(cam, Path("a.json"));
  EXPECT_EQ(Read(Path("a.json")).rfind("{", 0), 0u);
  EXPECT_TRUE(LoadCamera(Path("a.json")) == cam);
  Calibration pair;
  pair.cameras = {cam, cam};
  SaveCalibration(pair, Path("pair.yaml"));
  EXPECT_EQ(DetectCalibrationFormat(Path("pair.yaml")), CalibrationFormat::kOpenCV);
}

TEST_F(IoTest, RandomValuesRoundTripExactly) {
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-20, 20);
  auto value = [&] { return unit(rng) * std::pow(10.0, expo(rng)); };
  for (int iter = 0; iter < 30; ++iter) {
    for (ModelId model : kAllModels) {
      std::vector<double> p{std::abs(value()) + 1e-300, std::abs(value()) + 1e-300, value(), value()};
      for (int i = 0; i < NumDistortion(model); ++i) p.push_back(value());
      CameraModel cam(model, iter, 2 * iter, p);
      SaveCamera(cam, Path("r.yaml"), CalibrationFormat::kRos);
      EXPECT_TRUE(LoadCamera(Path("r.yaml")) == cam);
      SaveCamera(cam, Path("r.yml"), CalibrationFormat::kOpenCV);
      EXPECT_TRUE(LoadCamera(Path("r.yml")) == cam);
      SaveCamera(cam, Path("r.xml"), CalibrationFormat::kOpenCV);
      EXPECT_TRUE(LoadCamera(Path("r.xml")) == cam);
      if (model == ModelId::kPinhole || model == ModelId::kEquidistant) {
        cam.name = "cam0";
        SaveCamera(cam, Path("k.yaml"), CalibrationFormat::kKalibr);
        EXPECT_TRUE(LoadCamera(Path("k.yaml")) == cam);
      }
    }
  }
}

// ---- robustness ------------------------------------------------------------------------------------------

TEST_F(IoTest, MutatedFilesOnlyThrowFormatError) {
  // Valid seeds in every format.
  std::vector<std::string> seeds{kRosSample, kKalibrSample};
  Calibration stereo;
  stereo.cameras = {SampleCamera(ModelId::kRationalPolynomial), SampleCamera(ModelId::kEquidistant, 1)};
  stereo.cam_from_prev = {SampleTransform()};
  stereo.rectification = SampleRectification();
  for (const char* ext : {".yml", ".xml", ".json"}) {
    SaveCalibration(stereo, Path(std::string("s") + ext), CalibrationFormat::kOpenCV);
    seeds.push_back(Read(Path(std::string("s") + ext)));
    SaveCamera(SampleCamera(ModelId::kPlumbBob), Path(std::string("c") + ext), CalibrationFormat::kOpenCV);
    seeds.push_back(Read(Path(std::string("c") + ext)));
  }
  SaveCamera(WithExtras(SampleCamera(ModelId::kEquidistant)), Path("ros.yaml"), CalibrationFormat::kRos);
  seeds.push_back(Read(Path("ros.yaml")));
  const std::string tokens[] = {
      "[",  "]",    "{",  "}", "'",  "\"",   ":",    ": ",    "- ", "\n", "\n  ",        "#",  "!!", "&a ",
      "*a", "%",    "<",  ">", "</", "/>",   ".nan", "1e999", "-",  "0",  "99999999999", "\t", "|",  "!!opencv-matrix",
      "dt", "rows", "\\", ",", "?",  "\xff", "&"};

  std::mt19937 rng(20240601);
  const auto start = std::chrono::steady_clock::now();
  const std::string path = Path("mutant.txt");
  int iterations = 0, loaded = 0;
  for (; iterations < 4000; ++iterations) {
    if (std::chrono::steady_clock::now() - start > std::chrono::milliseconds(2500)) break;
    std::string text = seeds[rng() % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      const std::size_t pos = rng() % text.size();
      switch (rng() % 6) {
        case 0: text[pos] = static_cast<char>(rng() % 256); break;
        case 1: text.erase(pos, 1 + rng() % 8); break;
        case 2: text.insert(pos, tokens[rng() % (sizeof tokens / sizeof tokens[0])]); break;
        case 3: text.resize(pos); break;  // truncation
        case 4: text.insert(pos, text.substr(rng() % text.size(), rng() % 64)); break;
        case 5: text.insert(pos, std::string(1 + rng() % 80, "[{-<"[rng() % 4])); break;
      }
    }
    {
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f << text;
    }
    try {
      const Calibration c = LoadCalibration(path);
      ++loaded;
      // Whatever loaded must save again (in some format) without anything but FormatError.
      try {
        SaveCalibration(c, Path("resave.yml"), CalibrationFormat::kOpenCV);
      } catch (const FormatError&) {
      }
    } catch (const FormatError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "non-FormatError exception: " << e.what() << "\ninput:\n" << text;
      break;
    } catch (...) {
      ADD_FAILURE() << "non-std exception\ninput:\n" << text;
      break;
    }
  }
  EXPECT_GT(iterations, 200);
  RecordProperty("iterations", iterations);
  RecordProperty("loaded", loaded);
}

}  // namespace
}  // namespace stereorig
