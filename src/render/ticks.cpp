#include "render/ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/text.h"

namespace saltation::render {
namespace {

std::string label(const char* pattern, double value) {
  return with_minus_sign(format(pattern, value));
}

}  // namespace

std::vector<double> round_ticks(double min, double max, int count) {
  std::vector<double> values;
  if (count < 2 || !(max > min)) return {min, max};
  const double decade = std::pow(10.0, std::floor(std::log10(max - min)) - 1);
  for (double factor = 1; factor < 1e3; factor *= 10)
    for (double step : {1.0, 2.0, 2.5, 5.0}) {
      const double s = step * factor * decade;
      const long first = std::lround(std::ceil(min / s - 1e-9));
      const long last = std::lround(std::floor(max / s + 1e-9));
      if (last - first + 1 > count) continue;
      // k * s rather than a running sum, so 0.3 prints as 0.3; + 0.0 turns -0 into 0.
      for (long k = first; k <= last; ++k) values.push_back(static_cast<double>(k) * s + 0.0);
      return values;
    }
  return {min, max};
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(lo > 0) || !(hi > lo) || !std::isfinite(hi)) return ticks;
  const int k0 = static_cast<int>(std::floor(std::log10(lo))),
            k1 = static_cast<int>(std::ceil(std::log10(hi)));
  const double span = std::log10(hi / lo);
  const std::vector<double> multiples = span > 2.1 ? std::vector<double>{1}
                                        : span > 0.7
                                            ? std::vector<double>{1, 2, 5}
                                            : std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9};
  for (int k = k0; k <= k1; ++k)
    for (double m : multiples) {
      const double v = m * std::pow(10.0, k);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
    }
  return ticks;
}

std::string power_of_ten(int exponent) {
  if (exponent == 0) return "1";
  if (exponent == 1) return "10";
  static const char* const digits[] = {"\u2070", "\u00b9", "\u00b2", "\u00b3", "\u2074",
                                       "\u2075", "\u2076", "\u2077", "\u2078", "\u2079"};
  std::string text = exponent < 0 ? "10\u207b" : "10";
  for (char c : std::to_string(std::abs(exponent))) text += digits[c - '0'];
  return text;
}

std::string format_number(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "NaN" : value > 0 ? "inf" : "\u2212inf";
  const double magnitude = std::abs(value);
  if (magnitude == 0 || (magnitude >= 1e-3 && magnitude < 1e3)) return label("%.3g", value);
  if (magnitude >= 1e3 && magnitude < 1e4) return label("%.0f", value);  // %.3g: "1e+03"
  // printf rounds the mantissa and carries into the exponent; then drop the trailing zeros.
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2e", magnitude);
  std::string mantissa(buffer, std::strchr(buffer, 'e'));
  const int exponent = std::atoi(std::strchr(buffer, 'e') + 1);
  while (mantissa.back() == '0') mantissa.pop_back();
  if (mantissa.back() == '.') mantissa.pop_back();
  const std::string sign = value < 0 ? "\u2212" : "";
  if (mantissa == "1") return sign + power_of_ten(exponent);
  return sign + mantissa + "\u00d7" + power_of_ten(exponent);
}

std::string tick_label(double value, double step) {
  if (!(step > 0) || !std::isfinite(value) || std::abs(value) >= 1e4 || step < 1e-4)
    return format_number(value);
  int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  if (std::abs(step / std::pow(10.0, -decimals) - 2.5) < 1e-6) ++decimals;
  const std::string pattern = "%." + std::to_string(decimals) + "f";
  return label(pattern.c_str(), std::abs(value) < 1e-9 * step ? 0.0 : value);
}

}  // namespace saltation::render
