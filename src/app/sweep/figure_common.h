// What the figures of a sweep share: a colour and marker per branch, its title, the line of a
// fitted flux law, and how a figure is saved (PNG only when asked, a note on stderr unless quiet).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "app/plot/plot.h"
#include "app/sweep/figures.h"

namespace saltation::sweep {

struct BranchStyle {
  plot::Color color;
  plot::Marker marker;
};
BranchStyle style(const std::string& branch);
/// "trigger only", "down (from saltation)", ...: the branch as a legend names it.
std::string branch_title(const std::string& branch);
/// A Shields number as a figure names it ("%g").
std::string theta_text(double theta);
/// A line on stderr, "saltation figures: ...", unless the options say quiet.
void note(const FigureOptions& o, const std::string& msg);
/// A cell on a flux panel: its mean saturated flux with its error bar among the filled markers
/// when a run was sustained, and an open marker at q~ = 0 when a valid run stopped.
void add_flux_point(const Cell& c, plot::Series& kept, plot::Series& stopped);
/// The fitted flux law q~ = q~0 + A (theta - theta_c) theta^(1/2), p = (q~0, A, theta_c), as a
/// line in `color` from theta_c (where the law starts) to `theta_max`.
plot::Series flux_fit_curve(const Eigen::VectorXd& p, double theta_max, plot::Color color);
/// Writes the figure as a PNG when the options ask for PNGs, with room for the notes under a
/// single panel; a failure is a note, not an error (the CSVs are the record).
void save_png(plot::Figure fig, const std::filesystem::path& path, const FigureOptions& o);

}  // namespace saltation::sweep
