// Numbers as text: locale-independent, exact-round-trip formatting and whole-string parsing; and the
// printable excerpts of scalars that error messages quote.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <string>
#include <system_error>

#include "io_common.h"

namespace stereorig {
namespace io_internal {

std::string FormatDouble(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEni") == std::string::npos) {
    s += ".0";
  } else if (s.find('.') == std::string::npos) {
    const std::size_t e = s.find_first_of("eE");
    if (e != std::string::npos) s.insert(e, ".0");
  }
  return s;
}

bool ParseDouble(const std::string& s, double* v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '-' || *b == '+')) return false;
  }
  std::string rest(b, e);
  std::transform(rest.begin(), rest.end(), rest.begin(), [](unsigned char c) { return std::tolower(c); });
  const bool negative = !rest.empty() && rest[0] == '-';
  const std::string body = negative ? rest.substr(1) : rest;
  if (body == ".inf") {
    *v = negative ? -HUGE_VAL : HUGE_VAL;
    return true;
  }
  if (body == ".nan") {
    *v = std::nan("");
    return true;
  }
  const auto r = std::from_chars(b, e, *v, std::chars_format::general);
  return b != e && r.ec == std::errc() && r.ptr == e;
}

bool ParseInt(const std::string& s, long long* v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '-' || *b == '+')) return false;
  }
  const auto r = std::from_chars(b, e, *v, 10);
  return b != e && r.ec == std::errc() && r.ptr == e;
}

std::string Excerpt(const std::string& s) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMax) out += "...";
  return out;
}

}  // namespace io_internal
}  // namespace stereorig
