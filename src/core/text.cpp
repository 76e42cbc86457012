#include "core/text.h"

#include <cstdio>

namespace saltation {

std::string format(const char* pattern, double v) {
  char s[128];
  std::snprintf(s, sizeof s, pattern, v);
  return s;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : sep) + item;
  return out;
}

}  // namespace saltation
