// The pre-parse nesting / size guard for YAML and JSON text, run before yaml-cpp sees it.
#include <cstddef>
#include <string>
#include <vector>

#include "io_common.h"

namespace stereorig {
namespace io_internal {

namespace {

[[noreturn]] void TooDeep(const std::string& path, int line) {
  Fail(path, "",
       "nesting deeper than " + std::to_string(kMaxNesting) + " levels" +
           (line > 0 ? " at line " + std::to_string(line) : std::string()) + "; refusing to parse");
}

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

}  // namespace

// A YAML-aware scan that over-estimates nesting: block levels from an indentation stack (each block level
// needs deeper indentation or a compact "- " / "? " indicator), flow levels from [ and {, skipping quoted
// scalars, comments and block scalars. It never has to be exact: yaml-cpp has its own (much deeper)
// recursion guard behind it; this one keeps the stack use small whatever the caller's thread.
void CheckYamlNesting(const std::string& path, const std::string& s) {
  const std::size_t n = s.size();
  std::vector<int> block;  // indentation columns of the open block levels
  int flow = 0;            // open [ and {
  char quote = 0;          // inside a '...' or "..." scalar
  int block_scalar = -1;   // >= 0: inside a | or > scalar whose header line had this indentation
  int line_indent = 0;
  int line = 1;
  bool line_start = true;
  bool prev_blank = true;  // the previous character was blank (or the line start)
  char last_sig = 0;       // last significant character outside quotes; 0 right after a line start
  char token_first = 0;    // first character of the current / most recent token
  int token_len = 0;
  std::size_t nodes = 0;  // over-estimate of the node count: lines, commas, indicators, openers
  auto count_node = [&] {
    if (++nodes > kMaxYamlNodes)
      Fail(path, "", "more than " + std::to_string(kMaxYamlNodes) + " values; not a calibration file");
  };
  std::size_t i = 0;
  while (i < n) {
    if (line_start) {
      line_start = false;
      std::size_t j = i;
      int indent = 0;
      while (j < n && (s[j] == ' ' || s[j] == '\t')) ++j, ++indent;
      const bool empty_line = j >= n || s[j] == '\n' || s[j] == '\r';
      if (block_scalar >= 0) {
        if (empty_line || indent > block_scalar) {  // content of the block scalar: skip the line
          while (j < n && s[j] != '\n') ++j;
          i = j;
          continue;
        }
        block_scalar = -1;
      }
      if (quote == 0 && flow == 0 && !empty_line && s[j] != '#') {
        line_indent = indent;
        while (!block.empty() && block.back() > indent) block.pop_back();
        if (block.empty() || block.back() < indent) block.push_back(indent);
        int col = indent;
        // Compact nested entries on one line: "- - - x", "- ? x", ": - x".
        while (j + 1 < n && (s[j] == '-' || s[j] == '?' || s[j] == ':') && (s[j + 1] == ' ' || s[j + 1] == '\t')) {
          ++j, ++col;
          while (j < n && (s[j] == ' ' || s[j] == '\t')) ++j, ++col;
          block.push_back(col);
          count_node();
          if (static_cast<int>(block.size()) > kMaxNesting) TooDeep(path, line);
        }
        if (static_cast<int>(block.size()) + flow > kMaxNesting) TooDeep(path, line);
        last_sig = 0;
        token_first = 0;
        token_len = 0;
      }
      prev_blank = true;
      i = j;
      continue;
    }
    const char c = s[i];
    if (c == '\n') {
      count_node();
      ++i, ++line;
      line_start = true;
      prev_blank = true;
      continue;
    }
    if (quote == '"') {
      if (c == '\\') {
        i += 2;  // an escape; an escaped line break only shifts the line count
        continue;
      }
      if (c == '"') quote = 0, last_sig = c, prev_blank = false;
      ++i;
      continue;
    }
    if (quote == '\'') {
      if (c == '\'') {
        if (i + 1 < n && s[i + 1] == '\'') {  // '' is an escaped quote
          i += 2;
          continue;
        }
        quote = 0, last_sig = c, prev_blank = false;
      }
      ++i;
      continue;
    }
    if (IsBlank(c)) {
      prev_blank = true;
      ++i;
      continue;
    }
    if (c == '#' && prev_blank) {  // comment to the end of the line
      while (i < n && s[i] != '\n') ++i;
      continue;
    }
    const bool after_flow_indicator = last_sig == '[' || last_sig == '{' || last_sig == ',';
    const bool token_start = prev_blank || after_flow_indicator || (flow > 0 && last_sig == ':');
    if (token_start && (c == '"' || c == '\'')) {
      const bool after_indicator = last_sig == 0 || after_flow_indicator ||
                                   (last_sig == ':' && (prev_blank || flow > 0)) ||
                                   ((last_sig == '-' || last_sig == '?') && token_len == 1 && prev_blank);
      const bool after_property = prev_blank && (token_first == '!' || token_first == '&');
      if (after_indicator || after_property) {
        quote = c;
        prev_blank = false;
        ++i;
        continue;
      }
    }
    if (token_start && flow == 0 && (c == '|' || c == '>') &&
        (last_sig == 0 || last_sig == ':' || ((last_sig == '-' || last_sig == '?') && token_len == 1))) {
      block_scalar = line_indent;  // the header's rest of line is indicators or a comment
      while (i < n && s[i] != '\n') ++i;
      continue;
    }
    if (c == ',' || c == ':') count_node();
    if ((c == '[' || c == '{') && (flow > 0 || token_start)) {
      count_node();
      ++flow;
      if (flow + static_cast<int>(block.size()) > kMaxNesting) TooDeep(path, line);
      token_first = c, token_len = 1;
    } else if ((c == ']' || c == '}') && flow > 0) {
      --flow;
      token_first = c, token_len = 1;
    } else if (flow > 0 && c == ',') {
      token_first = c, token_len = 1;
    } else if (token_start) {
      token_first = c, token_len = 1;
    } else {
      ++token_len;
    }
    last_sig = c;
    prev_blank = false;
    ++i;
  }
}

}  // namespace io_internal
}  // namespace stereorig
