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
// our own bounded readers instead: yaml-cpp (behind the nesting/size guards) for YAML and JSON, and the
// iterative XML parser below. Both build a small tree (CvNode) of the keys we use, with every list and
// mapping capped, so memory stays small whatever the input.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cctype>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <string>
#include <vector>

#include "io_formats.h"

namespace stereorig {
namespace io_internal {
namespace {

// Our largest matrix is a 4x4 Q; distortion has at most 14 values.
constexpr long long kMaxMatrixValues = 64;
// Lists keep at most this many elements (their true length is kept in `count`); mappings may have no more.
constexpr std::size_t kMaxItems = 64;
// Nodes the tree may hold in all (YAML aliases could otherwise multiply them).
constexpr std::size_t kMaxTreeNodes = 20000;

// ---- the tree both readers build -----------------------------------------------------------------------

struct CvNode {
  enum Kind { kNone, kScalar, kSeq, kMap };
  Kind kind = kNone;
  std::string text;        // kScalar: the value, unescaped
  bool quoted = false;     // kScalar: written as a quoted string
  std::string tag;         // YAML tag ("...:opencv-matrix", "...:binary") or XML type_id
  std::size_t count = 0;   // kSeq: elements in the file; only the first kMaxItems are in `items`
  std::vector<CvNode> items;        // kSeq
  std::vector<std::string> keys;    // kMap, in file order
  std::vector<CvNode> values;       // kMap, parallel to keys

  const CvNode* Find(const std::string& key) const {
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return &values[i];
    return nullptr;
  }
};

const CvNode& NoneNode() {
  static const CvNode none;
  return none;
}

const CvNode& Get(const CvNode& map, const std::string& key) {
  const CvNode* n = map.kind == CvNode::kMap ? map.Find(key) : nullptr;
  return n ? *n : NoneNode();
}

bool CvHas(const CvNode& map, const std::string& key) { return Get(map, key).kind != CvNode::kNone; }

// Top-level keys the loader reads (optionally with the stereo suffix 1 or 2); the others are skipped
// without building anything.
bool IsUsedKey(const std::string& key) {
  static const char* const kBases[] = {"camera_matrix", "Camera_Matrix", "cameraMatrix", "distortion_coefficients",
                                       "Distortion_Coefficients", "distCoeffs", "dist_coeffs", "image_width",
                                       "image_Width", "image_height", "image_Height", "camera_name",
                                       "distortion_model", "rectification_matrix", "projection_matrix", "M", "D",
                                       "R", "T", "P", "Q"};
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

// ---- YAML / JSON through yaml-cpp -------------------------------------------------------------------

class YamlTreeBuilder {
 public:
  explicit YamlTreeBuilder(const std::string& path) : path_(path) {}

  CvNode Build(const YAML::Node& root) {
    CvNode out;
    out.kind = CvNode::kMap;
    for (auto it = root.begin(); it != root.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      const std::string key = it->first.Scalar();
      if (!IsUsedKey(key) || out.Find(key)) continue;  // duplicates: the first one counts
      out.keys.push_back(key);
      out.values.emplace_back();
      Convert(it->second, key, 1, &out.values.back());
    }
    return out;
  }

 private:
  void Convert(const YAML::Node& y, const std::string& key, int depth, CvNode* out) {
    if (depth > kMaxNesting) Fail(path_, key, "nested too deeply");
    if (++nodes_ > kMaxTreeNodes) Fail(path_, key, "too many values");
    if (!y.IsDefined() || y.IsNull()) return;
    out->tag = y.Tag();
    if (y.IsScalar()) {
      out->kind = CvNode::kScalar;
      out->text = y.Scalar();
      out->quoted = y.Tag() == "!";
    } else if (y.IsSequence()) {
      out->kind = CvNode::kSeq;
      std::size_t i = 0;
      for (auto it = y.begin(); it != y.end(); ++it, ++i) {
        if (i < kMaxItems) {
          out->items.emplace_back();
          Convert(*it, key + "[" + std::to_string(i) + "]", depth + 1, &out->items.back());
        }
      }
      out->count = i;
    } else if (y.IsMap()) {
      out->kind = CvNode::kMap;
      for (auto it = y.begin(); it != y.end(); ++it) {
        if (out->keys.size() >= kMaxItems) Fail(path_, key, "mapping has too many entries");
        if (!it->first.IsScalar()) Fail(path_, key, "mapping keys must be plain strings");
        out->keys.push_back(it->first.Scalar());
        out->values.emplace_back();
        Convert(it->second, key + "." + out->keys.back(), depth + 1, &out->values.back());
      }
    }
  }

  const std::string& path_;
  std::size_t nodes_ = 0;
};

// ---- XML: an iterative, validating parser for OpenCV's subset ---------------------------------------
// One <opencv_storage> root; elements, attributes (type_id is kept), text, comments, processing
// instructions and the five XML entities plus numeric references. No DTD, no CDATA. Element text is split
// into tokens at white space; a token in double quotes is a string (\" \\ \n \t \r escapes), like OpenCV.

class XmlTreeBuilder {
 public:
  XmlTreeBuilder(const std::string& path, const std::string& text) : path_(path), s_(text) {}

  CvNode Build() {
    CvNode root;
    root.kind = CvNode::kMap;
    SkipSpace();
    if (At("<?xml")) SkipPast("?>", "XML declaration");
    SkipMisc();
    if (!At("<")) Error("expected the <opencv_storage> root element");
    ++pos_;
    const std::string root_name = Name();
    if (root_name != "opencv_storage")
      Error("root element is <" + Excerpt(root_name) + ">, expected <opencv_storage>");
    std::string ignored;
    if (!Attributes(&ignored)) {
      std::vector<Frame> stack;
      stack.emplace_back(root_name, &root);
      while (!stack.empty()) Step(&stack);
    }
    SkipMisc();
    if (pos_ != s_.size()) Error("content after </opencv_storage>");
    return root;
  }

 private:
  struct Frame {
    Frame(std::string n, CvNode* v) : name(std::move(n)), node(v) {}
    std::string name;
    CvNode* node;        // nullptr: an element we skip (only validated)
    bool children = false;
    bool has_text = false;
    std::string text;    // raw text, for elements we keep
  };

  // Consumes text up to the next markup and that markup.
  void Step(std::vector<Frame>* stack) {
    const std::size_t lt = s_.find('<', pos_);
    const std::size_t end = lt == std::string::npos ? s_.size() : lt;
    AddText(&stack->back(), end);
    if (lt == std::string::npos) Error("unexpected end of file: <" + Excerpt(stack->back().name) + "> is not closed");
    if (At("<!--")) {
      pos_ += 4;
      SkipPast("-->", "comment");
      return;
    }
    if (At("<?")) {
      SkipPast("?>", "processing instruction");
      return;
    }
    if (At("<!")) Error("DOCTYPE, CDATA and other declarations are not supported");
    if (At("</")) {
      pos_ += 2;
      const std::string name = Name();
      SkipSpace();
      if (pos_ >= s_.size() || s_[pos_] != '>') Error("expected '>' after </" + Excerpt(name));
      ++pos_;
      if (name != stack->back().name)
        Error("</" + Excerpt(name) + "> does not close <" + Excerpt(stack->back().name) + ">");
      Finish(&stack->back(), stack->size() == 1);
      stack->pop_back();
      return;
    }
    ++pos_;
    const std::string name = Name();
    std::string type_id;
    const bool empty = Attributes(&type_id);
    Frame& parent = stack->back();
    parent.children = true;
    CvNode* node = nullptr;
    if (parent.node != nullptr && (stack->size() > 1 || IsUsedKey(name)) &&
        !(stack->size() == 1 && parent.node->Find(name))) {
      if (parent.node->keys.size() >= kMaxItems) Error("<" + Excerpt(parent.name) + "> has too many elements");
      if (++nodes_ > kMaxTreeNodes) Error("too many values");
      parent.node->kind = CvNode::kMap;
      parent.node->keys.push_back(name);
      parent.node->values.emplace_back();
      node = &parent.node->values.back();
      node->tag = type_id;
    }
    if (empty) return;
    if (static_cast<int>(stack->size()) >= kMaxNesting)
      Error("nesting deeper than " + std::to_string(kMaxNesting) + " levels");
    stack->emplace_back(name, node);  // `parent` is not used after this
  }

  void AddText(Frame* f, std::size_t end) {
    for (std::size_t i = pos_; i < end; ++i) {
      const unsigned char c = static_cast<unsigned char>(s_[i]);
      if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') Error("control character in text");
      if (!std::isspace(c)) f->has_text = true;
    }
    if (f->node != nullptr) f->text.append(s_, pos_, end - pos_);
    pos_ = end;
  }

  // Turns the collected text of an element without children into none / a scalar / a list of scalars.
  void Finish(Frame* f, bool is_root) {
    if (f->children && f->has_text) Error("<" + Excerpt(f->name) + "> mixes text and elements");
    if (is_root) {
      if (f->has_text) Error("text directly inside <opencv_storage>");
      return;
    }
    if (f->node == nullptr || f->children) return;
    CvNode& node = *f->node;
    const std::string& t = f->text;
    std::size_t i = 0, count = 0;
    std::vector<CvNode> items;
    while (true) {
      while (i < t.size() && std::isspace(static_cast<unsigned char>(t[i]))) ++i;
      if (i >= t.size()) break;
      CvNode item;
      item.kind = CvNode::kScalar;
      if (t[i] == '"') {
        std::size_t j = i + 1;
        std::string raw;
        while (j < t.size() && t[j] != '"') {
          if (t[j] == '\\' && j + 1 < t.size()) {
            const char e = t[j + 1];
            raw += e == 'n' ? '\n' : e == 't' ? '\t' : e == 'r' ? '\r' : e;
            j += 2;
          } else {
            raw += t[j++];
          }
        }
        if (j >= t.size()) Error("unterminated string in <" + Excerpt(f->name) + ">");
        item.text = Unescape(raw);
        item.quoted = true;
        i = j + 1;
      } else {
        std::size_t j = i;
        while (j < t.size() && !std::isspace(static_cast<unsigned char>(t[j]))) ++j;
        item.text = Unescape(t.substr(i, j - i));
        i = j;
      }
      if (++count <= kMaxItems) items.push_back(std::move(item));
    }
    if (count == 1) {
      node.kind = CvNode::kScalar;
      node.text = items[0].text;
      node.quoted = items[0].quoted;
    } else if (count > 1) {
      node.kind = CvNode::kSeq;
      node.count = count;
      node.items = std::move(items);
    }
    f->text.clear();
  }

  // Returns true for a self-closing tag. Keeps the type_id attribute.
  bool Attributes(std::string* type_id) {
    while (true) {
      const std::size_t before = pos_;
      SkipSpace();
      if (pos_ >= s_.size()) Error("unterminated tag");
      if (s_[pos_] == '>') {
        ++pos_;
        return false;
      }
      if (At("/>")) {
        pos_ += 2;
        return true;
      }
      if (pos_ == before) Error("expected white space before an attribute");
      const std::string name = Name();
      SkipSpace();
      if (pos_ >= s_.size() || s_[pos_] != '=') Error("expected '=' after attribute " + Excerpt(name));
      ++pos_;
      SkipSpace();
      if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\'')) Error("expected a quoted attribute value");
      const char q = s_[pos_++];
      std::size_t e = pos_;
      while (e < s_.size() && s_[e] != q) {
        if (s_[e] == '<') Error("'<' in an attribute value");
        ++e;
      }
      if (e >= s_.size()) Error("unterminated attribute value");
      const std::string value = Unescape(s_.substr(pos_, e - pos_));
      pos_ = e + 1;
      if (name == "type_id") *type_id = value;
    }
  }

  std::string Name() {
    const std::size_t b = pos_;
    auto start_char = [](unsigned char c) { return std::isalpha(c) || c == '_' || c == ':' || c >= 0x80; };
    auto name_char = [&](unsigned char c) { return start_char(c) || std::isdigit(c) || c == '-' || c == '.'; };
    if (pos_ >= s_.size() || !start_char(static_cast<unsigned char>(s_[pos_]))) Error("expected a tag name");
    while (pos_ < s_.size() && name_char(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    return s_.substr(b, pos_ - b);
  }

  // &lt; &gt; &amp; &quot; &apos; &#NN; &#xHH;
  std::string Unescape(const std::string& raw) {
    std::string out;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != '&') {
        out += raw[i];
        continue;
      }
      const std::size_t semi = raw.find(';', i);
      if (semi == std::string::npos || semi - i > 10) Error("bad entity reference");
      const std::string ent = raw.substr(i + 1, semi - i - 1);
      if (ent == "lt") out += '<';
      else if (ent == "gt") out += '>';
      else if (ent == "amp") out += '&';
      else if (ent == "quot") out += '"';
      else if (ent == "apos") out += '\'';
      else if (ent.size() > 1 && ent[0] == '#') {
        const bool hex = ent[1] == 'x' || ent[1] == 'X';
        long long cp = 0;
        const std::string digits = ent.substr(hex ? 2 : 1);
        if (digits.empty() || digits.size() > 8) Error("bad character reference &" + Excerpt(ent) + ";");
        for (char c : digits) {
          const int v = std::isdigit(static_cast<unsigned char>(c))         ? c - '0'
                        : hex && std::isxdigit(static_cast<unsigned char>(c)) ? std::tolower(c) - 'a' + 10
                                                                              : -1;
          if (v < 0) Error("bad character reference &" + Excerpt(ent) + ";");
          cp = cp * (hex ? 16 : 10) + v;
        }
        if (cp <= 0 || cp > 0x10FFFF) Error("bad character reference &" + Excerpt(ent) + ";");
        if (cp < 0x80) {
          out += static_cast<char>(cp);
        } else if (cp < 0x800) {
          out += static_cast<char>(0xC0 | (cp >> 6));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
          out += static_cast<char>(0xE0 | (cp >> 12));
          out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
          out += static_cast<char>(0xF0 | (cp >> 18));
          out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
          out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        }
      } else {
        Error("unknown entity &" + Excerpt(ent) + ";");
      }
      i = semi;
    }
    return out;
  }

  // White space, comments and processing instructions between top-level constructs.
  void SkipMisc() {
    while (true) {
      SkipSpace();
      if (At("<!--")) {
        pos_ += 4;
        SkipPast("-->", "comment");
      } else if (At("<?")) {
        SkipPast("?>", "processing instruction");
      } else {
        return;
      }
    }
  }

  void SkipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  void SkipPast(const char* end, const char* what) {
    const std::size_t e = s_.find(end, pos_);
    if (e == std::string::npos) Error(std::string("unterminated ") + what);
    pos_ = e + std::strlen(end);
  }
  bool At(const char* lit) const { return s_.compare(pos_, std::strlen(lit), lit) == 0; }

  [[noreturn]] void Error(const std::string& what) const {
    const std::size_t p = std::min(pos_, s_.size());
    const long line = 1 + std::count(s_.begin(), s_.begin() + static_cast<long>(p), '\n');
    Fail(path_, "", "XML: " + what + " (line " + std::to_string(line) + ")");
  }

  const std::string& path_;
  const std::string& s_;
  std::size_t pos_ = 0;
  std::size_t nodes_ = 0;
};

// ---- typed access with messages naming the key -------------------------------------------------------

std::string FindKey(const CvNode& root, std::initializer_list<const char*> keys) {
  for (const char* k : keys)
    if (CvHas(root, k)) return k;
  return std::string();
}

std::string CvKind(const CvNode& n) {
  switch (n.kind) {
    case CvNode::kNone: return "nothing";
    case CvNode::kMap: return "a mapping";
    case CvNode::kSeq: return "a list";
    case CvNode::kScalar: return (n.quoted ? "the string '" : "'") + Excerpt(n.text) + "'";
  }
  return "?";
}

double CvNumber(const std::string& path, const std::string& key, const CvNode& n) {
  double v = 0;
  if (n.kind != CvNode::kScalar || n.quoted || !ParseDouble(n.text, &v))
    Fail(path, key, "expected a number, got " + CvKind(n));
  if (!std::isfinite(v)) Fail(path, key, "value '" + Excerpt(n.text) + "' is not finite");
  return v;
}

int CvInt(const std::string& path, const std::string& key, const CvNode& n, int min_value) {
  long long v = 0;
  double r = 0;
  if (n.kind != CvNode::kScalar || n.quoted) Fail(path, key, "expected an integer, got " + CvKind(n));
  if (!ParseInt(n.text, &v)) {
    // OpenCV reads "640." as an integer too.
    if (!ParseDouble(n.text, &r) || !std::isfinite(r) || r != std::floor(r) || std::abs(r) > 1e15)
      Fail(path, key, "expected an integer, got " + CvKind(n));
    v = static_cast<long long>(r);
  }
  if (v < min_value) Fail(path, key, "must be >= " + std::to_string(min_value) + ", got " + std::to_string(v));
  if (v > INT_MAX) Fail(path, key, "value " + std::to_string(v) + " is too large");
  return static_cast<int>(v);
}

std::string CvString(const std::string& path, const std::string& key, const CvNode& n) {
  double unused = 0;
  if (n.kind != CvNode::kScalar || (!n.quoted && ParseDouble(n.text, &unused)))
    Fail(path, key, "expected a string, got " + CvKind(n));
  return n.text;
}

struct CvMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<double> v;  // row-major
  bool flat = false;      // given as a plain list rather than an opencv-matrix
};

CvMatrix ReadCvMatrix(const std::string& path, const std::string& key, const CvNode& n) {
  CvMatrix m;
  const CvNode* data = &n;
  long long expected = 0;
  if (n.kind == CvNode::kMap) {
    for (const char* f : {"rows", "cols", "dt"})
      if (!CvHas(n, f))
        Fail(path, key, std::string("expected an opencv-matrix (rows, cols, dt, data), missing '") + f + "'");
    m.rows = CvInt(path, key + ".rows", Get(n, "rows"), 0);
    m.cols = CvInt(path, key + ".cols", Get(n, "cols"), 0);
    const CvNode& dt = Get(n, "dt");
    if (dt.kind != CvNode::kScalar) Fail(path, key + ".dt", "expected a type string such as 'd', got " + CvKind(dt));
    const std::string& t = dt.text;
    std::size_t k = 0;
    while (k < t.size() && std::isdigit(static_cast<unsigned char>(t[k]))) ++k;
    const bool one_channel = k == 0 || t.substr(0, k) == "1";
    if (!one_channel || k + 1 != t.size() || !std::strchr("ucwsifdh", t[k]))
      Fail(path, key + ".dt", "expected a single-channel element type such as 'd', got '" + Excerpt(t) + "'");
    expected = static_cast<long long>(m.rows) * m.cols;
    if (expected > kMaxMatrixValues)
      Fail(path, key, "expected a small matrix, got " + std::to_string(m.rows) + "x" + std::to_string(m.cols));
    data = &Get(n, "data");
    if (data->tag.find("binary") != std::string::npos)
      Fail(path, key + ".data", "base64-encoded matrix data is not supported");
    long long count = 0;
    if (data->kind == CvNode::kSeq)
      count = static_cast<long long>(data->count);
    else if (data->kind == CvNode::kScalar)
      count = 1;
    else if (data->kind == CvNode::kMap)
      Fail(path, key + ".data", "expected a list of numbers, got a mapping");
    if (count != expected)
      Fail(path, key,
           "expected " + std::to_string(expected) + " values (rows " + std::to_string(m.rows) + ", cols " +
               std::to_string(m.cols) + "), got " + std::to_string(count));
    if (count == 0) return m;
  } else if (n.kind == CvNode::kSeq) {
    expected = static_cast<long long>(n.count);
    if (expected > kMaxMatrixValues)
      Fail(path, key, "expected a small matrix, got " + std::to_string(expected) + " values");
    m.rows = 1;
    m.cols = static_cast<int>(expected);
    m.flat = true;
  } else {
    Fail(path, key, "expected a matrix (!!opencv-matrix), got " + CvKind(n));
  }
  if (data->kind == CvNode::kSeq) {
    for (std::size_t i = 0; i < data->items.size(); ++i)
      m.v.push_back(CvNumber(path, key + ".data[" + std::to_string(i) + "]", data->items[i]));
  } else {
    m.v.push_back(CvNumber(path, key + ".data", *data));
  }
  if (static_cast<long long>(m.v.size()) != expected) Fail(path, key, "inconsistent data length");
  return m;
}

Eigen::MatrixXd AsShape(const std::string& path, const std::string& key, const CvMatrix& m, int rows, int cols) {
  const bool ok = (m.rows == rows && m.cols == cols) || (m.flat && m.cols == rows * cols);
  if (!ok)
    Fail(path, key,
         "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " +
             std::to_string(m.rows) + "x" + std::to_string(m.cols));
  Eigen::MatrixXd out(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) out(r, c) = m.v[static_cast<std::size_t>(r * cols + c)];
  return out;
}

std::vector<double> AsVector(const std::string& path, const std::string& key, const CvMatrix& m) {
  if (m.rows != 1 && m.cols != 1 && !m.v.empty())
    Fail(path, key,
         "expected a vector (1xN or Nx1), got " + std::to_string(m.rows) + "x" + std::to_string(m.cols));
  return m.v;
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
    case 0: *model = ModelId::kPinhole; dist->clear(); return;
    case 4:
    case 5: *model = ModelId::kPlumbBob; *dist = first(5); return;
    case 8: *model = ModelId::kRationalPolynomial; *dist = raw; return;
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
CameraModel ReadCvCamera(const std::string& path, const CvNode& root, const std::string& kkey,
                         const std::string& dkey, int index) {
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
  if (CvHas(root, rkey)) cam.set_rectification(AsShape(path, rkey, ReadCvMatrix(path, rkey, Get(root, rkey)), 3, 3));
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
    root = XmlTreeBuilder(path, text).Build();
  } else {
    std::string yaml = text;
    if (p != std::string::npos && yaml.compare(p, 5, "%YAML") == 0) yaml[p] = '#';  // "%YAML:1.0" is not YAML
    root = YamlTreeBuilder(path).Build(ParseYaml(path, yaml));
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
      Eigen::Matrix3d F =
          calib.cameras[1].K().inverse().transpose() * E * calib.cameras[0].K().inverse();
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
