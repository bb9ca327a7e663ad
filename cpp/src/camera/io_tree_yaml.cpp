// The YAML / JSON reader for OpenCV FileStorage files: the document yaml-cpp parsed (behind the
// nesting / size guards, see ParseYaml) converted to a capped CvNode tree of the keys the loader uses.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>

#include "io_common.h"
#include "io_tree.h"

namespace stereorig {
namespace io_internal {
namespace {

class YamlTreeBuilder {
 public:
  YamlTreeBuilder(const std::string& path, CvKeyFilter keep) : path_(path), keep_(keep) {}

  CvNode Build(const YAML::Node& root) {
    CvNode out;
    out.kind = CvNode::kMap;
    for (auto it = root.begin(); it != root.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      const std::string key = it->first.Scalar();
      if (!keep_(key) || out.Find(key)) continue;  // duplicates: the first one counts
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
  const CvKeyFilter keep_;
  std::size_t nodes_ = 0;
};

}  // namespace

CvNode BuildYamlTree(const std::string& path, const YAML::Node& root, CvKeyFilter keep) {
  return YamlTreeBuilder(path, keep).Build(root);
}

}  // namespace io_internal
}  // namespace stereorig
