#include "core/text.h"

#include <cstdio>

namespace saltation {

std::string format(const char* pattern, double v) {
  char s[128];
  std::snprintf(s, sizeof s, pattern, v);
  return s;
}

std::string with_minus_sign(std::string text) {
  if (!text.empty() && text[0] == '-') text.replace(0, 1, "\u2212");
  return text;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : sep) + item;
  return out;
}

}  // namespace saltation
