// Typed access to the CvNode tree, with messages naming the key: numbers, integers, strings and
// OpenCV matrices (opencv-matrix mappings or plain lists), checked and shaped.
#include <Eigen/Core>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <initializer_list>
#include <string>
#include <vector>

#include "io_common.h"
#include "io_tree.h"

namespace stereorig {
namespace io_internal {
namespace {

// Our largest matrix is a 4x4 Q; distortion has at most 14 values.
constexpr long long kMaxMatrixValues = 64;

const CvNode& NoneNode() {
  static const CvNode none;
  return none;
}

}  // namespace

const CvNode& Get(const CvNode& map, const std::string& key) {
  const CvNode* n = map.kind == CvNode::kMap ? map.Find(key) : nullptr;
  return n ? *n : NoneNode();
}

bool CvHas(const CvNode& map, const std::string& key) { return Get(map, key).kind != CvNode::kNone; }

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
         "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " + std::to_string(m.rows) +
             "x" + std::to_string(m.cols));
  Eigen::MatrixXd out(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) out(r, c) = m.v[static_cast<std::size_t>(r * cols + c)];
  return out;
}

std::vector<double> AsVector(const std::string& path, const std::string& key, const CvMatrix& m) {
  if (m.rows != 1 && m.cols != 1 && !m.v.empty())
    Fail(path, key, "expected a vector (1xN or Nx1), got " + std::to_string(m.rows) + "x" + std::to_string(m.cols));
  return m.v;
}

}  // namespace io_internal
}  // namespace stereorig
