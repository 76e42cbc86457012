#include "core/model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace saltation {

namespace {
constexpr double kG0 = 9.81;  // m/s^2: the stiffness scale k = k_hat g0 / D_mean keeps this g

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}
}  // namespace

double Model::shear_velocity(double shields) const {
  const double s = rho_s / rho_a;
  return std::sqrt(shields * (s - 1.0) * g_scale * d_mean);
}

double gamma_for_restitution(double k, double e, double c) {
  // e = exp(-(c gamma/2) t_c) with t_c = pi / sqrt(c k - (c gamma/2)^2): solve for gamma.
  const double L = -std::log(e);
  return 2.0 / c * std::sqrt(c * k) * L / std::sqrt(M_PI * M_PI + L * L);
}

double contact_duration(const ContactLaw& law, double c) {
  const double half = 0.5 * c * law.gamma;
  return M_PI / std::sqrt(c * law.k - half * half);
}

double contact_restitution(const ContactLaw& law, double c) {
  return std::exp(-0.5 * c * law.gamma * contact_duration(law, c));
}

double peak_overlap_per_speed(const ContactLaw& law, double c) {
  // xi(t) = (v/w) e^(-c gamma t/2) sin(w t) peaks where tan(w t) = 2w / (c gamma), and there
  // sin(w t) = w / sqrt(c k). At critical damping (w -> 0) the exponent tends to -1.
  const double ck = c * law.k, cg = c * law.gamma;
  const double w = std::sqrt(std::max(ck - 0.25 * cg * cg, 0.0));
  const double exponent = w > 0 ? cg / (2.0 * w) * std::atan2(2.0 * w, cg) : 1.0;
  return std::exp(-exponent) / std::sqrt(ck);
}

namespace {

// Bounds that hold between keys: what the neighbour grid, the wind's cells and the profile bins
// would allocate, said before anything is allocated (item by item, with the keys to change).
void check_sizes(const Scene& sc) {
  constexpr double kMaxArea = 1e7;   // D_mean^2: the neighbour grid has a cell or two per grain
  constexpr double kMaxCells = 1e6;  // wind cells and profile bins over the height
  const double area = sc.domain.width * sc.domain.height;
  if (area > kMaxArea)
    throw SceneError{
        sc.where(sc.domain.height > sc.domain.width ? "domain.height" : "domain.width") +
        ": the box of " + fmt(sc.domain.width) + " x " + fmt(sc.domain.height) +
        " D_mean (domain.width x domain.height) is " + fmt(area) + " D_mean^2; at most " +
        fmt(kMaxArea)};
  auto cells = [&](const char* key, double size) {
    if (sc.domain.height / size > kMaxCells)
      throw SceneError{sc.where(key) + ": " + fmt(size) + " D_mean cuts the " +
                       fmt(sc.domain.height) + " D_mean of domain.height into " +
                       fmt(sc.domain.height / size) + " cells; at most " + fmt(kMaxCells) +
                       " (at least " + fmt(sc.domain.height / kMaxCells) + " D_mean)"};
  };
  cells("wind.grid", sc.wind.grid);
  cells("measure.profile_bin", sc.measure.profile_bin);
}

// A dt far below t_c's needs (run.dt = 1e-9, a tiny d_mean or a huge stiffness) makes a run, or
// the bed's settling before it, of billions of steps: said at load, not found out by waiting.
void check_step_count(const Scene& sc, const Model& m) {
  const std::string key = sc.run.dt > 0 ? "run.dt" : "run.dt_fraction";
  const std::string why = sc.run.dt > 0
                              ? ""
                              : " (dt = run.dt_fraction x t_c, t_c = " + fmt(m.t_contact) +
                                    " s from contact.stiffness and grains.d_mean)";
  auto steps = [&](const char* what, double seconds, double limit) {
    if (seconds / m.dt > limit)
      throw SceneError{sc.where(key) + ": dt = " + fmt(m.dt) + " s" + why + " makes " + what +
                       " of " + fmt(seconds) + " s " + fmt(seconds / m.dt) + " steps; at most " +
                       fmt(limit) + " (dt >= " + fmt(seconds / limit) + " s)"};
  };
  steps("the run", sc.run.duration, kMaxRunSteps);
  if (sc.grains.count > 0) steps("the bed's settling", kSettleTimeMax, kMaxSettleSteps);
}

// The effects a scene names, each with what it needs (lift, exposure and feedback need drag).
Effects resolve_effects(const Scene& sc, const Model& m) {
  Effects e;
  if (sc.wind.enabled) {
    if (sc.wind.lift > 0 && sc.wind.drag == DragLaw::kNone)
      throw SceneError{sc.where("wind.lift") +
                       ": lift is c_l C_d and needs a drag law (wind.drag = cheng or durst)"};
    e.drag = sc.wind.drag;
    e.drag_integrator = sc.wind.drag_integrator;
    const bool drag = e.drag != DragLaw::kNone;
    e.lift = sc.wind.lift;
    e.exposure = sc.wind.exposure && drag;
    e.feedback = sc.wind.feedback && drag;  // without drag there is no grain stress
  }
  e.perturbation = {sc.perturbation.probability, sc.perturbation.interval,
                    sc.perturbation.lift_height * m.d_mean};
  // Captions only label the frames (caption_at): leaving them out keeps them from reaching the
  // world's timeline, where any event that is not a perturbation sets the Shields number.
  for (const Event& ev : sc.events)
    if (ev.kind != EventKind::kCaption) e.events.push_back(ev);
  std::stable_sort(e.events.begin(), e.events.end(),
                   [](const Event& a, const Event& b) { return a.t < b.t; });
  return e;
}

}  // namespace

Model resolve_model(const Scene& sc) {
  Model m;
  m.d_mean = sc.grains.d_mean;
  m.rho_s = sc.grains.density;
  m.width = sc.domain.width * m.d_mean;
  m.height = sc.domain.height * m.d_mean;
  m.area = m.width * m.d_mean;
  check_sizes(sc);
  m.gravity = sc.run.gravity;
  m.g_scale = m.gravity > 0 ? m.gravity : kG0;

  // Stiffness from k_hat; dashpots keep the paper's ratios gamma/sqrt(k) (k = 0.5, gamma = 0.3,
  // gamma_w = 0.8) unless a restitution is given.
  const double k = sc.contact.stiffness * kG0 / m.d_mean;
  const double ratio = std::sqrt(k / 0.5);
  m.grain = {k, sc.contact.restitution ? gamma_for_restitution(k, *sc.contact.restitution, 2.0)
                                       : 0.3 * ratio};
  m.bottom = {k, sc.contact.wall_restitution
                     ? gamma_for_restitution(k, *sc.contact.wall_restitution, 1.0)
                     : 0.8 * ratio};
  m.top = {k, m.grain.gamma};  // "reflective": the particle gamma (our choice)
  m.damping = sc.contact.damping;
  m.mass = sc.contact.mass;
  m.t_contact = contact_duration(m.grain, 2.0);
  m.restitution = contact_restitution(m.grain, 2.0);
  m.t_contact_bottom = contact_duration(m.bottom, 1.0);
  m.restitution_bottom = contact_restitution(m.bottom, 1.0);
  m.t_contact_top = contact_duration(m.top, 1.0);
  m.restitution_top = contact_restitution(m.top, 1.0);
  m.peak_per_speed_bottom = peak_overlap_per_speed(m.bottom, 1.0);
  m.peak_per_speed_top = peak_overlap_per_speed(m.top, 1.0);

  // Time step: undamped Verlet on xi'' = -2k xi is unstable for sqrt(2k) dt >= 2.
  m.dt_limit = 2.0 / std::sqrt(2.0 * k);
  m.dt = sc.run.dt > 0 ? sc.run.dt : sc.run.dt_fraction * m.t_contact;
  if (m.dt >= m.dt_limit) {
    const std::string key = sc.run.dt > 0 ? "run.dt" : "run.dt_fraction";
    throw SceneError{sc.where(key) + ": dt = " + fmt(m.dt) + " s is past the stability limit " +
                     fmt(m.dt_limit) + " s = 2/sqrt(2k) (" + fmt(m.dt_limit / m.t_contact) +
                     " t_c); use run.dt < " + fmt(m.dt_limit) + " (t_c = " + fmt(m.t_contact) +
                     " s)"};
  }
  check_step_count(sc, m);
  m.skin = sc.run.skin * m.d_mean;
  m.dilute_speed = sc.run.dilute_steps > 0
                       ? m.skin / (2.0 * m.dt * sc.run.dilute_steps)
                       : std::numeric_limits<double>::infinity();

  m.wind_on = sc.wind.enabled;
  m.rho_a = sc.fluid.density;
  m.mu = sc.fluid.viscosity;
  m.theta = sc.wind.shields;
  m.kappa = sc.wind.kappa;
  m.y0 = sc.wind.roughness * m.d_mean;
  m.u_star = m.shear_velocity(m.theta);
  m.theta_max = m.theta;
  for (const Event& e : sc.events)
    if (e.kind == EventKind::kShields) m.theta_max = std::max(m.theta_max, e.shields);
  m.rest_speed = 0.25 * std::sqrt(m.g_scale * m.d_mean);
  const double s = m.rho_s / m.rho_a;
  m.q_unit = m.rho_s * std::sqrt((s - 1.0) * m.g_scale * m.d_mean * m.d_mean * m.d_mean);
  if (m.wind_on && s <= 1.0) {
    throw SceneError{sc.where("fluid.density") + ": must be below grains.density (got " +
                     fmt(m.rho_a) + " >= " + fmt(m.rho_s) + " kg/m^3)"};
  }
  m.d_sigma = sc.grains.d_sigma;
  m.wind_grid = sc.wind.grid * m.d_mean;
  m.relaxation = sc.wind.relaxation;
  m.wind_update_interval = sc.wind.update_interval;
  m.seed = sc.run.seed;
  m.effects = resolve_effects(sc, m);
  return m;
}

}  // namespace saltation
