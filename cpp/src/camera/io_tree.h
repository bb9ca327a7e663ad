#pragma once
// Private to the OpenCV FileStorage reading (io_opencv.cpp): the small tree (CvNode) that our own bounded
// readers build in place of cv::FileStorage, and typed access to it. Every list and mapping is capped, so
// memory stays small whatever the input.
//
//   io_tree_yaml.cpp    BuildYamlTree: YAML and JSON through yaml-cpp
//   io_tree_xml.cpp     BuildXmlTree: an iterative, validating parser for OpenCV's XML subset
//   io_tree_values.cpp  typed access (numbers, integers, strings, opencv-matrix) with messages naming the key
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

namespace stereorig {
namespace io_internal {

// Lists keep at most this many elements (their true length is kept in `count`); mappings may have no more.
constexpr std::size_t kMaxItems = 64;
// Nodes the tree may hold in all (YAML aliases could otherwise multiply them).
constexpr std::size_t kMaxTreeNodes = 20000;

// ---- the tree both readers build -----------------------------------------------------------------------

struct CvNode {
  enum Kind { kNone, kScalar, kSeq, kMap };
  Kind kind = kNone;
  std::string text;               // kScalar: the value, unescaped
  bool quoted = false;            // kScalar: written as a quoted string
  std::string tag;                // YAML tag ("...:opencv-matrix", "...:binary") or XML type_id
  std::size_t count = 0;          // kSeq: elements in the file; only the first kMaxItems are in `items`
  std::vector<CvNode> items;      // kSeq
  std::vector<std::string> keys;  // kMap, in file order
  std::vector<CvNode> values;     // kMap, parallel to keys

  const CvNode* Find(const std::string& key) const {
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return &values[i];
    return nullptr;
  }
};

// ---- the readers -----------------------------------------------------------------------------------

// The top-level keys to build; the readers skip the others without building anything.
using CvKeyFilter = bool (*)(const std::string& key);

// `root` is the parsed top-level mapping (ParseYaml). Of duplicate top-level keys the first one counts.
CvNode BuildYamlTree(const std::string& path, const YAML::Node& root, CvKeyFilter keep);
// `text` is the whole file: one <opencv_storage> root in OpenCV's XML subset (io_tree_xml.cpp says which).
CvNode BuildXmlTree(const std::string& path, const std::string& text, CvKeyFilter keep);

// ---- typed access with messages naming the key -------------------------------------------------------

// The value under `key`, or a kNone node when `map` is not a mapping or has no such key.
const CvNode& Get(const CvNode& map, const std::string& key);
bool CvHas(const CvNode& map, const std::string& key);
// The first of `keys` that `root` has, or "" when it has none.
std::string FindKey(const CvNode& root, std::initializer_list<const char*> keys);
// What the node is, for messages: "nothing", "a list", "the string 'abc'", ...
std::string CvKind(const CvNode& n);

// An unquoted, finite number.
double CvNumber(const std::string& path, const std::string& key, const CvNode& n);
// An unquoted integer >= min_value (OpenCV also reads "640." as one).
int CvInt(const std::string& path, const std::string& key, const CvNode& n, int min_value);
// A scalar that is quoted or does not read as a number.
std::string CvString(const std::string& path, const std::string& key, const CvNode& n);

struct CvMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<double> v;  // row-major
  bool flat = false;      // given as a plain list rather than an opencv-matrix
};

// An opencv-matrix (rows, cols, single-channel dt, data; small, not base64) or a plain list of numbers.
CvMatrix ReadCvMatrix(const std::string& path, const std::string& key, const CvNode& n);
// The values as a rows x cols matrix; a plain list must hold rows * cols values (row-major).
Eigen::MatrixXd AsShape(const std::string& path, const std::string& key, const CvMatrix& m, int rows, int cols);
// The values of a 1xN or Nx1 (or empty) matrix.
std::vector<double> AsVector(const std::string& path, const std::string& key, const CvMatrix& m);

}  // namespace io_internal
}  // namespace stereorig
