#include "devices/uri.h"

#include <cctype>

#include "stereorig/core/error.h"

namespace stereorig::devices {
namespace {

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string Decode(const std::string& s, const std::string& uri) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%') {
      const int hi = i + 2 < s.size() ? HexValue(s[i + 1]) : -1;
      const int lo = i + 2 < s.size() ? HexValue(s[i + 2]) : -1;
      if (hi < 0 || lo < 0) throw InvalidArgument("uri: bad percent escape in '" + uri + "'");
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

}  // namespace

Uri ParseUri(const std::string& text) {
  Uri uri;
  uri.text = text;
  const std::size_t sep = text.find("://");
  if (sep == std::string::npos || sep == 0)
    throw InvalidArgument("uri: expected '<backend>://<device>', e.g. 'openni2://' or 'freenect://0', got '" + text +
                          "'");
  for (std::size_t i = 0; i < sep; ++i) {
    const char c = text[i];
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '-' && c != '.')
      throw InvalidArgument("uri: bad scheme in '" + text + "'");
    uri.scheme += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  std::string rest = text.substr(sep + 3);
  // The query starts at the first '?'. OpenNI2 device ids ("1d27/0601@2/5") have none.
  const std::size_t q = rest.find('?');
  std::string query;
  if (q != std::string::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  uri.target = Decode(rest, text);
  std::size_t start = 0;
  while (start < query.size()) {
    std::size_t end = query.find('&', start);
    if (end == std::string::npos) end = query.size();
    const std::string item = query.substr(start, end - start);
    if (!item.empty()) {
      const std::size_t eq = item.find('=');
      const std::string key = Decode(item.substr(0, eq), text);
      const std::string value = eq == std::string::npos ? "1" : Decode(item.substr(eq + 1), text);
      if (key.empty()) throw InvalidArgument("uri: empty option name in '" + text + "'");
      uri.query[key] = value;
    }
    start = end + 1;
  }
  return uri;
}

}  // namespace stereorig::devices
