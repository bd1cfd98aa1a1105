#include "radiomap/types.hpp"

#include <cctype>
#include <cstdio>

namespace radiomap {

bool parse_mac(const std::string& text, Mac& out) {
  if (text.size() != 17) return false;
  Mac value = 0;
  for (int byte = 0; byte < 6; ++byte) {
    const std::size_t i = static_cast<std::size_t>(byte) * 3;
    if (byte > 0 && text[i - 1] != ':' && text[i - 1] != '-') return false;
    int b = 0;
    for (int k = 0; k < 2; ++k) {
      const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(text[i + k])));
      int d;
      if (c >= '0' && c <= '9')
        d = c - '0';
      else if (c >= 'a' && c <= 'f')
        d = c - 'a' + 10;
      else
        return false;
      b = b * 16 + d;
    }
    value = (value << 8) | static_cast<Mac>(b);
  }
  out = value;
  return true;
}

std::string format_mac(Mac mac) {
  char buf[18];
  std::snprintf(buf, sizeof buf, "%02x:%02x:%02x:%02x:%02x:%02x", static_cast<unsigned>((mac >> 40) & 0xff),
                static_cast<unsigned>((mac >> 32) & 0xff), static_cast<unsigned>((mac >> 24) & 0xff),
                static_cast<unsigned>((mac >> 16) & 0xff), static_cast<unsigned>((mac >> 8) & 0xff),
                static_cast<unsigned>(mac & 0xff));
  return buf;
}

}  // namespace radiomap
