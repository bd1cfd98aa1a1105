#pragma once
// Private to radiomap_report: how the report prints numbers.
#include <cmath>
#include <cstdio>
#include <string>

namespace radiomap::report::detail {

/// `v` with `prec` decimals; "n/a" when not finite; a value that rounds to zero prints without a sign ("-0.0" ->
/// "0.0").
inline std::string fixed(double v, int prec) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

}  // namespace radiomap::report::detail
