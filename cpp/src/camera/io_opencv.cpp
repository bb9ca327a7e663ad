// OpenCV FileStorage calibration files (YAML "%YAML:1.0", XML, and JSON):
//
//  * one camera, as samples/cpp/calibration.cpp (and the tutorial camera_calibration.cpp, aruco's
//    tutorial_camera_params.yml, opencv-doc's left_intrinsics.yml) write it: image_width, image_height,
//    camera_matrix (3x3), distortion_coefficients (required; Nx1 or 1xN; N = 4, 5 -> plumb_bob,
//    8 -> rational_polynomial, 12 / 14 -> rational_polynomial if the thin prism / tilt terms are zero, else
//    an error). Other keys (nframes, flags, per-view errors, ...) are ignored. Also accepted: Camera_Matrix /
//    cameraMatrix, Distortion_Coefficients / distCoeffs / dist_coeffs, image_Width / image_Height.
//  * a stereo pair, as samples/cpp/stereo_calib.cpp writes it: intrinsics.yml (M1 D1 M2 D2, each D required
//    with its M; size 0x0 unless given), extrinsics.yml (R T R1 R2 P1 P2 Q; no cameras) or both in one file.
//    R T -> cam_from_prev[0] (R may also be a Rodrigues 3-vector); R1 R2 P1 P2 Q ->
//    Calibration::rectification; E and F are ignored on load and recomputed on save (E = [T]x R,
//    F = K2^-T E K1^-1 scaled to F[2][2] = 1 as cv::stereoCalibrate does).
//
// Keys OpenCV does not have, written by us and optional on load: distortion_model (so equidistant and
// pinhole survive; without it the model follows the coefficient count), camera_name, and the ROS extras
// rectification_matrix / projection_matrix when they are not the defaults. In stereo files a per-camera key
// takes the suffix 1 or 2 (image_width1, distortion_model2, ...) when the two cameras differ; the key without
// suffix applies to both. Pinhole cameras are written with 5 zero coefficients.
//
// Writing uses cv::FileStorage (doubles as %.16e: 17 significant digits, exact round trips). Reading does
// NOT: cv::FileStorage in OpenCV 4.6 crashes and hangs on some malformed files, so the text goes through
// our own bounded readers instead (io_tree.h): yaml-cpp (behind the nesting/size guards) for YAML and
// JSON, and an iterative XML parser. Both build a small tree (CvNode) of the keys we use, with every list
// and mapping capped, so memory stays small whatever the input.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include "io_formats.h"
#include "io_tree.h"

namespace stereorig {
namespace io_internal {
namespace {

// ---- reading (the CvNode tree, io_tree.h) -------------------------------------------------------

// Top-level keys the loader reads (optionally with the stereo suffix 1 or 2); the others are skipped
// without building anything.
bool IsUsedKey(const std::string& key) {
  static const char* const kBases[] = {"camera_matrix",
                                       "Camera_Matrix",
                                       "cameraMatrix",
                                       "distortion_coefficients",
                                       "Distortion_Coefficients",
                                       "distCoeffs",
                                       "dist_coeffs",
                                       "image_width",
                                       "image_Width",
                                       "image_height",
                                       "image_Height",
                                       "camera_name",
                                       "distortion_model",
                                       "rectification_matrix",
                                       "projection_matrix",
                                       "M",
                                       "D",
                                       "R",
                                       "T",
                                       "P",
                                       "Q"};
  std::string base = key;
  if (!base.empty() && (base.back() == '1' || base.back() == '2')) {
    for (const char* b : kBases)
      if (key == b) return true;
    base.pop_back();
  }
  for (const char* b : kBases)
    if (base == b) return true;
  return false;
}

// The coefficients of an OpenCV distortion vector as one of our models; `model_name` is the optional
// distortion_model key (nullptr when absent).
void InterpretDistortion(const std::string& path, const std::string& dkey, const std::string& mkey,
                         const std::vector<double>& raw, const std::string* model_name, ModelId* model,
                         std::vector<double>* dist) {
  const std::size_t n = raw.size();
  const std::string count = std::to_string(n);
  const std::string where = dkey.empty() ? std::string("distortion_coefficients") : dkey;
  auto first = [&](std::size_t k) {
    std::vector<double> d(raw.begin(), raw.begin() + static_cast<long>(std::min(k, n)));
    d.resize(k, 0.0);
    return d;
  };
  auto no_thin_prism = [&] {
    if ((n == 12 || n == 14) && !AllZeroFrom(raw, 8))
      Fail(path, where,
           "thin prism/tilted model not supported (coefficients s1 s2 s3 s4" +
               std::string(n == 14 ? " tauX tauY" : "") + " must be zero)");
  };
  if (model_name != nullptr) {
    ModelId m = ModelId::kPinhole;
    try {
      m = ParseModelName(*model_name);
    } catch (const InvalidArgument&) {
      Fail(path, mkey,
           "unknown distortion model '" + Excerpt(*model_name) +
               "' (expected pinhole, plumb_bob, rational_polynomial or equidistant (alias fisheye))");
    }
    *model = m;
    switch (m) {
      case ModelId::kPinhole:
        if (!AllZeroFrom(raw, 0))
          Fail(path, where, "distortion_model is pinhole but the coefficients are not all zero");
        dist->clear();
        return;
      case ModelId::kPlumbBob:
        if (n == 0 || n == 4 || n == 5) {
          *dist = first(5);
          return;
        }
        if (n == 8 || n == 12 || n == 14) {
          no_thin_prism();
          if (!AllZeroFrom(raw, 5)) Fail(path, where, "distortion_model is plumb_bob but k4 k5 k6 are not zero");
          *dist = first(5);
          return;
        }
        Fail(path, where, "plumb_bob takes 4 or 5 coefficients (k1 k2 p1 p2 [k3]), got " + count);
      case ModelId::kRationalPolynomial:
        if (n == 0 || n == 4 || n == 5 || n == 8) {
          *dist = first(8);
          return;
        }
        if (n == 12 || n == 14) {
          no_thin_prism();
          *dist = first(8);
          return;
        }
        Fail(path, where, "rational_polynomial takes 8 coefficients (k1 k2 p1 p2 k3 k4 k5 k6), got " + count);
      case ModelId::kEquidistant:
        if (n != 4) Fail(path, where, "equidistant takes 4 coefficients (k1 k2 k3 k4), got " + count);
        *dist = raw;
        return;
    }
  }
  switch (n) {
    case 0:
      *model = ModelId::kPinhole;
      dist->clear();
      return;
    case 4:
    case 5:
      *model = ModelId::kPlumbBob;
      *dist = first(5);
      return;
    case 8:
      *model = ModelId::kRationalPolynomial;
      *dist = raw;
      return;
    case 12:
    case 14:
      no_thin_prism();
      *model = ModelId::kRationalPolynomial;
      *dist = first(8);
      return;
    default: Fail(path, where, "expected 4, 5, 8, 12 or 14 coefficients, got " + count);
  }
}

// One camera: `kkey`/`dkey` name its matrices; index -1 for a single-camera file, else 0 / 1 for the
// suffixes 1 / 2 of the stereo layout.
CameraModel ReadCvCamera(const std::string& path, const CvNode& root, const std::string& kkey, const std::string& dkey,
                         int index) {
  const std::string s = index < 0 ? std::string() : std::to_string(index + 1);
  auto find = [&](std::initializer_list<const char*> bases) -> std::string {
    if (!s.empty())
      for (const char* b : bases)
        if (CvHas(root, b + s)) return b + s;
    for (const char* b : bases)
      if (CvHas(root, b)) return b;
    return std::string();
  };
  const std::string wkey = find({"image_width", "image_Width"});
  const std::string hkey = find({"image_height", "image_Height"});
  if (wkey.empty() != hkey.empty())
    Fail(path, wkey.empty() ? "image_width" + s : "image_height" + s,
         "missing (" + (wkey.empty() ? hkey : wkey) + " is present)");
  const int w = wkey.empty() ? 0 : CvInt(path, wkey, Get(root, wkey), 0);
  const int h = hkey.empty() ? 0 : CvInt(path, hkey, Get(root, hkey), 0);

  const Eigen::Matrix3d K = AsShape(path, kkey, ReadCvMatrix(path, kkey, Get(root, kkey)), 3, 3);
  // Every producer writes the distortion next to K; requiring it also catches files cut short after K.
  if (dkey.empty())
    Fail(path, index < 0 ? std::string("distortion_coefficients") : "D" + s, "missing (required with " + kkey + ")");
  const std::vector<double> raw = AsVector(path, dkey, ReadCvMatrix(path, dkey, Get(root, dkey)));
  const std::string mkey = find({"distortion_model"});
  std::string model_name;
  if (!mkey.empty()) model_name = CvString(path, mkey, Get(root, mkey));
  ModelId model = ModelId::kPinhole;
  std::vector<double> dist;
  InterpretDistortion(path, dkey, mkey, raw, mkey.empty() ? nullptr : &model_name, &model, &dist);

  CameraModel cam = MakeCamera(path, kkey, model, K, dist, w, h);
  const std::string nkey = find({"camera_name"});
  if (!nkey.empty()) {
    const CvNode& name = Get(root, nkey);
    if (name.kind != CvNode::kScalar) Fail(path, nkey, "expected a string, got " + CvKind(name));
    cam.name = name.text;
  }
  const std::string rkey = "rectification_matrix" + s;
  if (CvHas(root, rkey)) {
    const Eigen::Matrix3d R = AsShape(path, rkey, ReadCvMatrix(path, rkey, Get(root, rkey)), 3, 3);
    if (!IsRotation(R)) Fail(path, rkey, "not a rotation (R^T R = I, det R = +1)");
    cam.set_rectification(R);
  }
  const std::string pkey = "projection_matrix" + s;
  if (CvHas(root, pkey)) cam.set_projection(AsShape(path, pkey, ReadCvMatrix(path, pkey, Get(root, pkey)), 3, 4));
  return cam;
}

// ---- writing (cv::FileStorage) ------------------------------------------------------------------

cv::Mat ToCv(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

// Pinhole as 5 zeros, so OpenCV users get a usable plumb_bob vector; distortion_model says pinhole.
cv::Mat DistortionMat(const CameraModel& cam, bool column) {
  std::vector<double> d = cam.dist();
  if (cam.model() == ModelId::kPinhole) d.assign(5, 0.0);
  Eigen::MatrixXd m(column ? static_cast<Eigen::Index>(d.size()) : 1, column ? 1 : static_cast<Eigen::Index>(d.size()));
  for (std::size_t i = 0; i < d.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    m(column ? k : 0, column ? 0 : k) = d[i];
  }
  return ToCv(m);
}

// A string scalar. Not `fs << key << value`: FileStorage's operator<< reads a value starting with '[' or
// '{' as the start of a collection.
void WriteString(cv::FileStorage& fs, const std::string& key, const std::string& value) { cv::write(fs, key, value); }

void WriteExtras(cv::FileStorage& fs, const CameraModel& cam, const std::string& suffix) {
  if (cam.rectification() != Eigen::Matrix3d::Identity())
    fs << "rectification_matrix" + suffix << ToCv(cam.rectification());
  if (cam.has_projection()) fs << "projection_matrix" + suffix << ToCv(cam.projection());
}

}  // namespace

Calibration LoadOpenCV(const std::string& path, const std::string& text) {
  const std::size_t p = text.find_first_not_of(" \t\r\n");
  CvNode root;
  if (p != std::string::npos && text[p] == '<') {
    root = BuildXmlTree(path, text, IsUsedKey);
  } else {
    std::string yaml = text;
    if (p != std::string::npos && yaml.compare(p, 5, "%YAML") == 0) yaml[p] = '#';  // "%YAML:1.0" is not YAML
    root = BuildYamlTree(path, ParseYaml(path, yaml), IsUsedKey);
  }

  Calibration calib;
  const std::string kkey = FindKey(root, {"camera_matrix", "Camera_Matrix", "cameraMatrix"});
  const std::string dkey =
      FindKey(root, {"distortion_coefficients", "Distortion_Coefficients", "distCoeffs", "dist_coeffs"});
  const bool has_m1 = CvHas(root, "M1"), has_m2 = CvHas(root, "M2");
  if (!kkey.empty() && (has_m1 || has_m2))
    Fail(path, has_m1 ? "M1" : "M2", "present together with " + kkey + "; expected one camera or a stereo pair");
  if (!kkey.empty()) {
    calib.cameras.push_back(ReadCvCamera(path, root, kkey, dkey, -1));
  } else if (has_m1 || has_m2) {
    if (!has_m1) Fail(path, "M1", "missing (M2 is present)");
    calib.cameras.push_back(ReadCvCamera(path, root, "M1", CvHas(root, "D1") ? "D1" : "", 0));
    if (has_m2) calib.cameras.push_back(ReadCvCamera(path, root, "M2", CvHas(root, "D2") ? "D2" : "", 1));
  } else if (!dkey.empty()) {
    Fail(path, "camera_matrix", "missing (" + dkey + " is present)");
  } else if (CvHas(root, "D1") || CvHas(root, "D2")) {
    Fail(path, "M1", "missing (D1/D2 are present)");
  }

  const bool has_r = CvHas(root, "R"), has_t = CvHas(root, "T");
  if (has_r != has_t) Fail(path, has_r ? "T" : "R", "missing (R and T come together)");
  if (has_r) {
    if (calib.cameras.size() == 1)
      Fail(path, "R", "R and T relate two cameras but the file holds one (expected M1 and M2)");
    const CvMatrix Rm = ReadCvMatrix(path, "R", Get(root, "R"));
    Eigen::Matrix3d R;
    if (Rm.v.size() == 3 && (Rm.rows == 1 || Rm.cols == 1)) {  // a Rodrigues vector
      cv::Mat rvec(3, 1, CV_64F), Rcv;
      for (int i = 0; i < 3; ++i) rvec.at<double>(i) = Rm.v[static_cast<std::size_t>(i)];
      cv::Rodrigues(rvec, Rcv);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R(r, c) = Rcv.at<double>(r, c);
    } else {
      R = AsShape(path, "R", Rm, 3, 3);
    }
    CheckRotation(path, "R", R);
    const std::vector<double> t = AsVector(path, "T", ReadCvMatrix(path, "T", Get(root, "T")));
    if (t.size() != 3) Fail(path, "T", "expected 3 values, got " + std::to_string(t.size()));
    calib.cam_from_prev.emplace_back(R, Eigen::Vector3d(t[0], t[1], t[2]));
  }

  const char* rect_keys[] = {"R1", "R2", "P1", "P2", "Q"};
  int present = 0;
  for (const char* k : rect_keys) present += CvHas(root, k) ? 1 : 0;
  if (present > 0 && present < 5)
    for (const char* k : rect_keys)
      if (!CvHas(root, k)) Fail(path, k, "missing (R1, R2, P1, P2 and Q come together)");
  if (present == 5) {
    StereoRectification r;
    r.R1 = AsShape(path, "R1", ReadCvMatrix(path, "R1", Get(root, "R1")), 3, 3);
    r.R2 = AsShape(path, "R2", ReadCvMatrix(path, "R2", Get(root, "R2")), 3, 3);
    r.P1 = AsShape(path, "P1", ReadCvMatrix(path, "P1", Get(root, "P1")), 3, 4);
    r.P2 = AsShape(path, "P2", ReadCvMatrix(path, "P2", Get(root, "P2")), 3, 4);
    r.Q = AsShape(path, "Q", ReadCvMatrix(path, "Q", Get(root, "Q")), 4, 4);
    calib.rectification = r;
  }
  if (calib.cameras.empty() && calib.cam_from_prev.empty() && !calib.rectification)
    Fail(path, "",
         "no calibration found: expected camera_matrix, M1/D1/M2/D2, R/T or R1/R2/P1/P2/Q (is this an image "
         "list or another kind of FileStorage file?)");
  return calib;
}

std::string WriteOpenCV(const Calibration& calib, const std::string& path, CvTextFormat format) {
  const std::size_t n = calib.cameras.size();
  if (n > 2)
    Fail(path, "",
         "the OpenCV format holds one camera or a stereo pair, got " + std::to_string(n) +
             " cameras (use the Kalibr format)");
  CheckChain(path, calib);
  if (calib.cam_from_prev.size() > 1)
    Fail(path, "cam_from_prev",
         "the OpenCV format holds one R/T pair, got " + std::to_string(calib.cam_from_prev.size()));
  if (n == 0 && calib.cam_from_prev.empty() && !calib.rectification)
    Fail(path, "", "nothing to write: no camera, no R/T and no rectification");
  for (const CameraModel& cam : calib.cameras)
    if (!cam.rectification().allFinite() || !cam.projection().allFinite())
      Fail(path, "", "rectification/projection not finite");

  const int flags = cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
                    (format == CvTextFormat::kXml    ? cv::FileStorage::FORMAT_XML
                     : format == CvTextFormat::kJson ? cv::FileStorage::FORMAT_JSON
                                                     : cv::FileStorage::FORMAT_YAML);
  const char* ext = format == CvTextFormat::kXml ? ".xml" : format == CvTextFormat::kJson ? ".json" : ".yml";
  cv::FileStorage fs(ext, flags);
  if (!fs.isOpened()) Fail(path, "", "cv::FileStorage cannot open a writer");

  if (n == 1) {
    const CameraModel& cam = calib.cameras[0];
    fs << "image_width" << cam.width() << "image_height" << cam.height();
    if (!cam.name.empty()) WriteString(fs, "camera_name", cam.name);
    // distortion_model first: a file cut short then loses the coefficients (an error), not the model.
    WriteString(fs, "distortion_model", cam.model_name());
    fs << "camera_matrix" << ToCv(cam.K());
    fs << "distortion_coefficients" << DistortionMat(cam, /*column=*/true);
    WriteExtras(fs, cam, "");
  } else if (n == 2) {
    const CameraModel& a = calib.cameras[0];
    const CameraModel& b = calib.cameras[1];
    if (a.width() == b.width() && a.height() == b.height()) {
      fs << "image_width" << a.width() << "image_height" << a.height();
    } else {
      fs << "image_width1" << a.width() << "image_height1" << a.height();
      fs << "image_width2" << b.width() << "image_height2" << b.height();
    }
    if (a.name == b.name) {
      if (!a.name.empty()) WriteString(fs, "camera_name", a.name);
    } else {
      if (!a.name.empty()) WriteString(fs, "camera_name1", a.name);
      if (!b.name.empty()) WriteString(fs, "camera_name2", b.name);
    }
    if (a.model() == b.model()) {
      WriteString(fs, "distortion_model", a.model_name());
    } else {
      WriteString(fs, "distortion_model1", a.model_name());
      WriteString(fs, "distortion_model2", b.model_name());
    }
    fs << "M1" << ToCv(a.K()) << "D1" << DistortionMat(a, false);
    fs << "M2" << ToCv(b.K()) << "D2" << DistortionMat(b, false);
  }
  if (!calib.cam_from_prev.empty()) {
    const Rigid3d& T = calib.cam_from_prev[0];
    fs << "R" << ToCv(T.R) << "T" << ToCv(T.t);
    if (n == 2) {
      Eigen::Matrix3d tx;
      tx << 0, -T.t.z(), T.t.y(), T.t.z(), 0, -T.t.x(), -T.t.y(), T.t.x(), 0;
      const Eigen::Matrix3d E = tx * T.R;
      Eigen::Matrix3d F = calib.cameras[1].K().inverse().transpose() * E * calib.cameras[0].K().inverse();
      if (std::abs(F(2, 2)) > FLT_EPSILON) F /= F(2, 2);
      fs << "E" << ToCv(E) << "F" << ToCv(F);
    }
  }
  if (calib.rectification) {
    const StereoRectification& r = *calib.rectification;
    fs << "R1" << ToCv(r.R1) << "R2" << ToCv(r.R2) << "P1" << ToCv(r.P1) << "P2" << ToCv(r.P2) << "Q" << ToCv(r.Q);
  }
  if (n == 2) {
    WriteExtras(fs, calib.cameras[0], "1");
    WriteExtras(fs, calib.cameras[1], "2");
  }
  return fs.releaseAndGetString();
}

}  // namespace io_internal
}  // namespace stereorig
