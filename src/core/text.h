// Small text helpers shared by every layer: a number as its shortest exact text or through a
// printf pattern, the minus sign of a printed label, a value with its uncertainty, and a list
// joined with a separator.
#pragma once

#include <string>
#include <vector>

namespace saltation {

/// The shortest text that reads back as the same double (std::to_chars; "nan" for every NaN):
/// numbers in files read back by a program (results.csv, plan values, folder names).
std::string shortest(double v);
/// One number through a printf pattern: format("%.3g", 0.01234) is "0.0123".
std::string format(const char* pattern, double v);
/// The text with a leading '-' as the typographic minus sign (U+2212), as in print: for labels
/// drawn on frames and figures.
std::string with_minus_sign(std::string text);
/// "1.523 ± 0.052": the uncertainty to two significant digits, the value to the same place (the
/// value alone, "%.4g", when the uncertainty is not a positive number).
std::string format_plus_minus(double v, double e);
/// The items with `sep` between them.
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");

}  // namespace saltation
