#include "app/sweep/fig2.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "app/sweep/figure_common.h"
#include "core/text.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

using plot::Figure;
using plot::Marker;
using plot::Panel;
using plot::Series;

namespace {

// Two columns of a CSV file by name (none when the file or a column is missing).
std::vector<double> read_column_pair(const fs::path& csv, const std::string& xname,
                                     const std::string& yname, std::vector<double>& ys) {
  std::ifstream in(csv);
  std::string line;
  std::vector<double> xs;
  ys.clear();
  if (!std::getline(in, line)) return xs;
  const auto header = split_csv_line(line);
  const auto xi = std::find(header.begin(), header.end(), xname) - header.begin();
  const auto yi = std::find(header.begin(), header.end(), yname) - header.begin();
  if (xi >= static_cast<long>(header.size()) || yi >= static_cast<long>(header.size())) return xs;
  while (std::getline(in, line)) {
    const auto cells = split_csv_line(line);
    if (static_cast<long>(cells.size()) <= std::max(xi, yi)) continue;
    xs.push_back(std::strtod(cells[xi].c_str(), nullptr));
    ys.push_back(std::strtod(cells[yi].c_str(), nullptr));
  }
  return xs;
}

}  // namespace

void make_fig2(const std::string& dir, const std::vector<ResultRow>& rows,
               const std::vector<std::string>& branches, const FigureOptions& o,
               const fs::path& out) {
  std::vector<const ResultRow*> picks;
  auto find = [&](const std::string& b, double t, std::uint64_t s) -> const ResultRow* {
    for (const ResultRow& r : rows)
      if (r.branch == b && r.theta == t && r.seed == s) return &r;
    return nullptr;
  };
  for (const Fig2Pick& k : o.fig2) {
    if (const ResultRow* r = find(k.branch, k.theta, k.seed))
      picks.push_back(r);
    else
      note(o, "fig2: no run " + k.branch + " theta " + theta_text(k.theta) + " seed " +
                  std::to_string(k.seed));
  }
  if (o.fig2.empty()) {
    // Near the onset of the first branch: the highest theta where a run stopped (the one that
    // took longest) and the lowest theta where one kept going.
    const std::string b =
        branches.empty() ? ""
                         : (std::find(branches.begin(), branches.end(), "trigger") != branches.end()
                                ? "trigger"
                                : branches.front());
    const ResultRow* stop = nullptr;
    const ResultRow* go = nullptr;
    for (const ResultRow& r : rows) {
      if (r.branch != b || r.status != "ok") continue;
      if (r.settled && (!stop || r.theta > stop->theta ||
                        (r.theta == stop->theta && r.settling_time > stop->settling_time)))
        stop = &r;
      if (r.sustained && (!go || r.theta < go->theta)) go = &r;
    }
    if (stop) picks.push_back(stop);
    if (go) picks.push_back(go);
  }
  std::ofstream csv(out / "fig2.csv");
  csv << "panel,branch,theta,seed,t,q_tilde\n";
  Figure fig;
  fig.panel_height = 430;
  int k = 0;
  for (const ResultRow* r : picks) {
    std::vector<double> q;
    const std::vector<double> t =
        read_column_pair(fs::path(dir) / r->run / "timeseries.csv", "t", "q_tilde", q);
    if (t.empty()) {
      note(o, "fig2: no time series for " + r->run);
      continue;
    }
    const char letter = static_cast<char>('a' + k++);
    for (std::size_t i = 0; i < t.size(); ++i)
      csv << letter << ',' << r->branch << ',' << shortest(r->theta) << ',' << r->seed << ','
          << shortest(t[i]) << ',' << shortest(q[i]) << '\n';
    Panel p;
    char title[256];
    // A scene's own perturbation events (fig2a.toml's at 9, 10, 11 s) run in any branch.
    std::string what = branch_title(r->branch);
    if (r->perturbations > 0 && r->branch != "perturbation")
      what = (r->branch == "trigger" ? std::string("trigger") : what) + " + " +
             std::to_string(r->perturbations) +
             (r->perturbations == 1 ? " perturbation" : " perturbations");
    std::snprintf(
        title, sizeof title, "Fig. 2%c: %s, θ = %s, seed %llu: %s", letter, what.c_str(),
        theta_text(r->theta).c_str(), static_cast<unsigned long long>(r->seed),
        r->settled
            ? ("the flux stopped at t = " + theta_text(r->settling_time + r->t_target) + " s")
                  .c_str()
            : "the flux kept going");
    p.title = title;
    p.x.label = "time t (s)";
    p.y.label = "flux q̃";
    p.x.min = 0;
    p.x.max = std::max(r->t_end, t.back());
    Series s;
    s.color = style(r->branch).color;
    s.marker = Marker::kNone;
    s.line_width = 1.6;
    s.x = t;
    s.y = q;
    p.series.push_back(s);
    if (r->t_target > 0) p.vlines.push_back({r->t_target, ""});
    fig.panels.push_back(p);
  }
  if (fig.panels.empty()) {
    note(o, "fig2: no runs to show");
  } else {
    save_png(fig, out / "fig2.png", o);
  }
}

}  // namespace saltation::sweep
