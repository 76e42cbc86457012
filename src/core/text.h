// Small text helpers shared by every layer: one number through a printf pattern, the minus sign
// of a printed label, and a list joined with a separator.
#pragma once

#include <string>
#include <vector>

namespace saltation {

/// One number through a printf pattern: format("%.3g", 0.01234) is "0.0123".
std::string format(const char* pattern, double v);
/// The text with a leading '-' as the typographic minus sign (U+2212), as in print: for labels
/// drawn on frames and figures.
std::string with_minus_sign(std::string text);
/// The items with `sep` between them.
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");

}  // namespace saltation
