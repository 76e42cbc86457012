// Round numbers for axes and their labels, shared by the frame overlays and the figures'
// plotter: where the ticks go (linear or logarithmic) and how a value reads ("0.35", "1.2×10⁴",
// "10⁻³", with a real minus sign).
#pragma once

#include <string>
#include <vector>

namespace saltation::render {

/// At most `count` round values in [min, max]: the multiples of the smallest 1, 2, 2.5 or 5 times
/// a power of ten that keeps within the count ({min, max} when none does).
std::vector<double> round_ticks(double min, double max, int count);

/// The ticks of a logarithmic axis from lo to hi (0 < lo < hi): the powers of ten; also 2 and 5
/// times them when the range spans about two decades or less, and every whole multiple of them
/// when it spans less than a factor of 5.
std::vector<double> log_ticks(double lo, double hi);

/// "10⁻⁴", "1", "10", "10²".
std::string power_of_ten(int exponent);

/// A value as printed, three significant digits: "0.35", "1500", "1.2×10⁴", "10⁻⁵", "−2".
std::string format_number(double value);

/// A tick's label. On a linear axis, `step` is the spacing of its ticks and every label gets the
/// decimals the step needs ("0.0", "0.5", "1.0"; "0.25" for steps of 2.5 × 10^k), so the labels
/// of one axis line up; with step 0 (a logarithmic axis, a lone value), or beyond what fixed
/// decimals print well, it is format_number.
std::string tick_label(double value, double step = 0);

}  // namespace saltation::render
