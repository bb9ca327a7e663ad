// The XML reader for OpenCV FileStorage files: an iterative, validating parser for OpenCV's subset,
// building a capped CvNode tree of the keys the loader uses. Iterative (an explicit element stack), so
// deep nesting cannot exhaust the caller's stack.
//
// One <opencv_storage> root; elements, attributes (type_id is kept), text, comments, processing
// instructions and the five XML entities plus numeric references. No DTD, no CDATA. Element text is split
// into tokens at white space; a token in double quotes is a string (\" \\ \n \t \r escapes), like OpenCV.
#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "io_common.h"
#include "io_tree.h"

namespace stereorig {
namespace io_internal {
namespace {

class XmlTreeBuilder {
 public:
  XmlTreeBuilder(const std::string& path, const std::string& text, CvKeyFilter keep)
      : path_(path), s_(text), keep_(keep) {}

  CvNode Build() {
    CvNode root;
    root.kind = CvNode::kMap;
    SkipSpace();
    if (At("<?xml")) SkipPast("?>", "XML declaration");
    SkipMisc();
    if (!At("<")) Error("expected the <opencv_storage> root element");
    ++pos_;
    const std::string root_name = Name();
    if (root_name != "opencv_storage") Error("root element is <" + Excerpt(root_name) + ">, expected <opencv_storage>");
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
    CvNode* node;  // nullptr: an element we skip (only validated)
    bool children = false;
    bool has_text = false;
    std::string text;  // raw text, for elements we keep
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
    if (parent.node != nullptr && (stack->size() > 1 || keep_(name)) &&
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
      if (ent == "lt")
        out += '<';
      else if (ent == "gt")
        out += '>';
      else if (ent == "amp")
        out += '&';
      else if (ent == "quot")
        out += '"';
      else if (ent == "apos")
        out += '\'';
      else if (ent.size() > 1 && ent[0] == '#') {
        const bool hex = ent[1] == 'x' || ent[1] == 'X';
        long long cp = 0;
        const std::string digits = ent.substr(hex ? 2 : 1);
        if (digits.empty() || digits.size() > 8) Error("bad character reference &" + Excerpt(ent) + ";");
        for (char c : digits) {
          const int v = std::isdigit(static_cast<unsigned char>(c))           ? c - '0'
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
  const CvKeyFilter keep_;
  std::size_t pos_ = 0;
  std::size_t nodes_ = 0;
};

}  // namespace

CvNode BuildXmlTree(const std::string& path, const std::string& text, CvKeyFilter keep) {
  return XmlTreeBuilder(path, text, keep).Build();
}

}  // namespace io_internal
}  // namespace stereorig
