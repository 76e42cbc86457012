#include "core/text.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace saltation {

std::string shortest(double v) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string format(const char* pattern, double v) {
  char s[128];
  std::snprintf(s, sizeof s, pattern, v);
  return s;
}

std::string with_minus_sign(std::string text) {
  if (!text.empty() && text[0] == '-') text.replace(0, 1, "\u2212");
  return text;
}

std::string format_plus_minus(double v, double e) {
  char buf[96];
  if (!std::isfinite(e) || e <= 0) {
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
  }
  const int decimals = std::clamp(1 - static_cast<int>(std::floor(std::log10(e))), 0, 12);
  std::snprintf(buf, sizeof buf, "%.*f ± %.*f", decimals, v, decimals, e);
  return buf;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : sep) + item;
  return out;
}

}  // namespace saltation
