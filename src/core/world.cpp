#include "core/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/bed_surface.h"
#include "core/contacts.h"

namespace saltation {

namespace {
// x wrapped into [0, L) when the one-box shift of the step was not enough: a grain that moved more
// than L_x in one step, or x = -tiny where -tiny + L rounds to L itself. Rare: off the fast path.
double wrap_periodic(double x, double w) {
  if (x != x) return x;  // NaN stays NaN (the guard reports it)
  x = std::fmod(x, w);   // exact, in (-w, w); fmod of an infinity is NaN
  if (x < 0) x += w;     // in [0, w], where rounding can land on w
  return x < w || x != x ? x : 0.0;
}

// -1 (bottom), +1 (top) when the grain touches that wall moving into it so fast that the wall's
// spring would let it sink past its diameter (v_n peak_per_speed > d), else 0. Branch-free.
inline int wall_too_fast(double y, double vy, double d, double top, double fb, double ft) {
  const double r = 0.5 * d;
  const int bottom = (y < r) & (-vy * fb > d);
  const int lid = (y + r > top) & (vy * ft > d);
  return lid - bottom;
}

}  // namespace

World::World(const Model& model, Grains grains)
    : model_(model),
      grains_(std::move(grains)),
      neighbors_(model.width, model.height, model.skin),
      rng_(model.seed),
      theta_(model.theta),
      wind_interval_(model.wind_update_interval) {
  if (model_.wind_on) {
    wind_.emplace(model_);
    if (model_.effects.drag != DragLaw::kNone) fluid_.emplace(model_);
  }
  set_periodic_perturbation(model_.effects.perturbation.probability,
                            model_.effects.perturbation.interval);
  neighbors_.set_dilute_speed(model_.dilute_speed);
  grains_changed();
}

void World::list_effects() {
  effects_.clear();
  if (model_.gravity > 0) effects_.push_back("gravity");
  effects_.push_back("contacts");
  effects_.push_back("walls");
  if (fluid_) {
    effects_.push_back(fluid_->law() == DragLaw::kCheng ? "drag_cheng" : "drag_durst");
    if (fluid_->lift_on()) effects_.push_back("lift");
    if (fluid_->exposure_on()) effects_.push_back("exposure");
    if (fluid_->feedback_on()) effects_.push_back("wind_feedback");
  }
  if (wind_) effects_.push_back("wind_profile");
  if (model_.effects.perturbation.probability > 0) effects_.push_back("perturbation");
  if (!model_.effects.events.empty()) effects_.push_back("events");
}

void World::set_lift(double c_l) {
  if (!fluid_) throw std::invalid_argument("lift is c_l C_d and needs a drag law");
  model_.effects.lift = c_l;
  fluid_->set_lift(c_l);
  // The accelerations with the new lift, as a world built with it starts from.
  forces_only(true, true, true, true);
  list_effects();
}

void World::set_feedback(bool on) {
  if (!fluid_) throw std::invalid_argument("the grain-stress feedback needs a drag law");
  model_.effects.feedback = on;
  fluid_->set_feedback(on);
  wind_->set_feedback(on);
  update_bed();  // the profile of the new setting now, not at the next wind update
  list_effects();
}

void World::set_periodic_perturbation(double probability, double interval) {
  Perturbation& p = model_.effects.perturbation;
  p.probability = probability;
  p.interval = interval;
  // The first one an interval from now.
  next_perturb_ = probability > 0 ? t_ + interval : std::numeric_limits<double>::infinity();
  schedule();
  list_effects();
}

void World::schedule() {
  const std::vector<Event>& events = model_.effects.events;
  next_due_ = std::min(
      next_event_ < events.size() ? events[next_event_].t : std::numeric_limits<double>::infinity(),
      next_perturb_);
}

// ---------------------------------------------------------------------------------------------
// The step: velocity Stoermer-Verlet. Velocity-dependent forces (dashpots, drag, lift) see the
// predicted velocity v + dt a_old; the update v += dt (a_old + a_new)/2 then completes the step.
// With the exponential drag integrator (the default when there is drag) the fluid pass completes
// the step instead: the same trapezoid for the other forces, exact relaxation under the drag
// (stable for any dt; fluid.cpp has the derivation).
void World::step() {
  move_grains();  // x += dt v + dt^2 a/2;  v -> v + dt a
  if (neighbors_.stale()) {
    check_at(steps_ + 1, t_ + model_.dt);  // a guard at every rebuild: cheap, and on time
    neighbors_.rebuild(grains_);
  } else {
    neighbors_.refresh(grains_);  // the dilute grains' pairs (if any)
  }
  start_forces();  // a = -g e_y
  // The wind update at the end of this step needs the grains that touch each other, at these
  // positions: the contact pass flags them as it goes.
  const bool wind_due = wind_ && (steps_ + 1) % wind_interval_ == 0;
  if (wind_due) touching_.assign(grains_.size(), 0);
  add_contact_forces(model_, neighbors_, grains_, wind_due ? touching_.data() : nullptr);
  add_wall_forces(model_, grains_);
  if (settling_damping_ > 0) add_settling_damping();
  if (fluid_) fluid_->step(grains_, *wind_);  // drag, lift, grain-stress tally
  if (!fluid_ || !fluid_->exponential()) {
    finish_velocities();  // v += dt (a_new - a_old)/2
  }                       // (exponential: done by the fluid pass)
  t_ += model_.dt;
  ++steps_;
  if (wind_due) update_wind();  // h0 and the wind profile
  if (t_ >= next_due_) apply_due_events();
}
// ---------------------------------------------------------------------------------------------

// Branch-free, so it vectorizes: the one-box shift of x is a select, and the rare x it leaves
// outside [0, L_x) is fixed in a scalar sweep afterwards.
void World::move_grains() {
  const double dt = model_.dt, half_dt2 = 0.5 * dt * dt, w = model_.width;
  Grains& g = grains_;
  const std::size_t n0 = g.n_fixed, n = g.size();
  step_x_.resize(n);
  step_y_.resize(n);
  double* __restrict sx = step_x_.data();
  double* __restrict sy = step_y_.data();
  double* __restrict x = g.x.data();
  double* __restrict y = g.y.data();
  double* __restrict vx = g.vx.data();
  double* __restrict vy = g.vy.data();
  double* __restrict ax = g.ax.data();
  double* __restrict ay = g.ay.data();
  double* __restrict axo = g.ax_old.data();
  double* __restrict ayo = g.ay_old.data();
  const double* __restrict d = g.d.data();
  const double top = model_.height;
  const double fb = model_.peak_per_speed_bottom, ft = model_.peak_per_speed_top;
  int outside = 0, too_fast = 0;
#pragma omp simd reduction(| : outside, too_fast)
  for (std::size_t i = n0; i < n; ++i) {
    sx[i] = dt * vx[i] + half_dt2 * ax[i];
    sy[i] = dt * vy[i] + half_dt2 * ay[i];
    double xi = x[i] + sx[i];
    xi = xi >= w ? xi - w : xi;
    xi = xi < 0 ? xi + w : xi;
    outside |= !(xi < w) | (xi < 0);  // NaN too
    x[i] = xi;
    y[i] += sy[i];
    vx[i] += dt * ax[i];
    vy[i] += dt * ay[i];
    axo[i] = ax[i];
    ayo[i] = ay[i];
    too_fast |= wall_too_fast(y[i], vy[i], d[i], top, fb, ft) != 0;
  }
  if (outside)
    for (std::size_t i = n0; i < n; ++i)
      if (!(x[i] < w) || x[i] < 0) x[i] = wrap_periodic(x[i], w);  // keeps x in [0, L_x) exactly
  if (too_fast) hard_wall_collisions();
  neighbors_.moved(n0, n, sx, sy);
}

// A grain that touches a wall while moving into it faster than d / peak_per_speed would sink
// past its own diameter on the wall's spring (and, fast enough, pass it within a step). The
// spring-dashpot's restitution does not depend on the speed, so the collision's outcome is known
// exactly: the grain is reflected as by a hard wall at its contact plane, the overlap it would
// have reached this step mirrored back inside and shrunk by e, its normal velocity times -e (and,
// with full damping, v_x times e^2 = exp(-gamma t_c), what the dashpot takes over a contact).
// Exact for straight flight within the step: the other forces of the step are off by dt a.
// Rare (counted, and the run warns): off the fast path.
void World::hard_wall_collisions() {
  Grains& g = grains_;
  const double top = model_.height;
  const double fb = model_.peak_per_speed_bottom, ft = model_.peak_per_speed_top;
  const bool full = model_.damping == Damping::kFull;
  const long step = steps_ + 1;
  std::vector<std::size_t> rescued;
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    const int wall = wall_too_fast(g.y[i], g.vy[i], g.d[i], top, fb, ft);
    if (wall == 0) continue;
    // A grain thrown into the same wall at the step after its rescue is held there by a force
    // the spring cannot bear (run.gravity against contact.stiffness, say), not bouncing off it.
    if (last_rescue_step_ == steps_ &&
        std::find(last_rescued_.begin(), last_rescued_.end(), i) != last_rescued_.end()) {
      std::ostringstream s;
      s << "pressed into the " << (wall < 0 ? "bottom" : "top") << " wall at " << std::abs(g.vy[i])
        << " m/s two steps in a row: a force holds it past what the wall's spring can stop; "
           "the contact stiffness is too low for it, or dt too large";
      throw NumericalError(step, t_ + model_.dt, static_cast<long>(i), s.str());
    }
    const double r = 0.5 * g.d[i], y_new = g.y[i];
    const double e = wall < 0 ? model_.restitution_bottom : model_.restitution_top;
    // The overlap the grain would have reached, mirrored inside; a reflection longer than the
    // box (km/s) stops at the far wall's contact plane instead of passing it.
    if (wall < 0)
      g.y[i] = std::min(r + e * (r - y_new), std::max(top - r, r));
    else
      g.y[i] = std::max(top - r - e * (y_new + r - top), std::min(r, top - r));
    step_y_[i] += g.y[i] - y_new;  // the neighbour list tracks the true displacement
    fastest_rescue_ = std::max(fastest_rescue_, std::abs(g.vy[i]));
    g.vy[i] *= -e;
    if (full) g.vx[i] *= e * e;
    ++wall_rescues_;
    rescued.push_back(i);
  }
  last_rescued_ = std::move(rescued);
  last_rescue_step_ = step;
}

void World::start_forces() {
  Grains& g = grains_;
  std::fill(g.ax.begin() + g.n_fixed, g.ax.end(), 0.0);
  std::fill(g.ay.begin() + g.n_fixed, g.ay.end(), -model_.gravity);
}

void World::add_settling_damping() {
  Grains& g = grains_;
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    g.ax[i] -= settling_damping_ * g.vx[i];
    g.ay[i] -= settling_damping_ * g.vy[i];
  }
}

void World::finish_velocities() {
  const double half_dt = 0.5 * model_.dt;
  Grains& g = grains_;
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    g.vx[i] += half_dt * (g.ax[i] - g.ax_old[i]);
    g.vy[i] += half_dt * (g.ay[i] - g.ay_old[i]);
  }
}

void World::update_bed() {
  set_bed(resting_grains(model_, neighbors_, grains_));
}

void World::set_bed(const std::vector<std::uint8_t>& resting) {
  h0_ = bed_height(grains_, resting);
  if (wind_) {
    wind_->set_bed(h0_);
    wind_->set_shear(model_.shear_velocity(theta_));
    wind_->rebuild(t_ - last_wind_update_);
    last_wind_update_ = t_;
  }
}

void World::refresh_bed_height() {
  if (!wind_) h0_ = bed_height(grains_, resting_grains(model_, neighbors_, grains_));
}

void World::update_wind() {
  if (ramp_t1_ > ramp_t0_) {
    const double f = std::clamp((t_ - ramp_t0_) / (ramp_t1_ - ramp_t0_), 0.0, 1.0);
    theta_ = ramp_from_ + f * (ramp_to_ - ramp_from_);
    if (f >= 1.0) ramp_t1_ = -1;
  }
  set_bed(resting_grains(model_, grains_, std::move(touching_)));
}

void World::apply_due_events() {
  const std::vector<Event>& events = model_.effects.events;
  const Perturbation& periodic = model_.effects.perturbation;
  for (; next_due_ <= t_; schedule()) {
    // The periodic perturbation first when both are due at the same time.
    if (next_event_ >= events.size() || next_perturb_ <= events[next_event_].t) {
      perturb(periodic.probability);
      next_perturb_ += periodic.interval;
      continue;
    }
    const Event& e = events[next_event_++];
    if (e.kind == EventKind::kPerturb) {
      perturb(e.probability >= 0 ? e.probability : periodic.probability);
    } else if (e.t_end > e.t) {
      ramp_t0_ = e.t;
      ramp_t1_ = e.t_end;
      ramp_from_ = theta_;
      ramp_to_ = e.shields;
    } else {
      set_shields(e.shields);
    }
  }
}

void World::replace_timeline(const Model& other) {
  const std::vector<Event>& events = other.effects.events;
  if (next_event_ > 0)
    throw std::logic_error("replace_timeline: an event has acted already, at t = " +
                           std::to_string(model_.effects.events.front().t) + " s");
  for (const Event& e : events)
    if (!(e.t > t_))
      throw std::logic_error("replace_timeline: an event at t = " + std::to_string(e.t) +
                             " s is not ahead of the world's t = " + std::to_string(t_) + " s");
  model_.effects.events = events;
  model_.theta_max = other.theta_max;
  schedule();
  list_effects();
}

void World::set_shields(double theta) {
  theta_ = theta;
  ramp_t1_ = -1;
  if (wind_) update_bed();
}

int World::perturb(double probability) {
  ++perturbations_;
  const auto surface =
      surface_grains(grains_, resting_grains(model_, neighbors_, grains_), model_.width);
  int lifted = 0;
  for (std::size_t i : surface) {
    if (rng_.uniform() < probability) {
      grains_.y[i] += model_.effects.perturbation.lift_height;
      ++lifted;
    }
  }
  if (lifted > 0) {
    neighbors_.rebuild(grains_);
    update_bed();
  }
  return lifted;
}

void World::release_triggers(const TriggerSection& trigger) {
  if (trigger.count <= 0) return;
  update_bed();
  const double h0 = h0_, dm = model_.d_mean;
  const double lo = std::min(h0 + trigger.height_min * dm, model_.height - dm);
  const double hi = std::min(h0 + trigger.height_max * dm, model_.height - dm);
  for (int n = 0; n < trigger.count; ++n) {
    // Diameter from the bed's distribution; a free spot by rejection (a few tries, then anywhere).
    double d = dm * std::clamp(1.0 + model_.d_sigma * rng_.normal(), 0.5, 1.5);
    double x = 0, y = 0;
    for (int attempt = 0; attempt < 100; ++attempt) {
      x = rng_.uniform(0.0, model_.width);
      y = rng_.uniform(lo, std::max(lo, hi));
      bool free = true;
      for (std::size_t j = 0; j < grains_.size() && free; ++j) {
        const double dx = periodic_dx(grains_.x[j] - x, model_.width), dy = grains_.y[j] - y;
        const double reach = 0.5 * (grains_.d[j] + d);
        free = dx * dx + dy * dy >= reach * reach;
      }
      if (free) break;
    }
    const double vx = (trigger.start == TriggerStart::kWind && wind_) ? wind_->u(y) : 0.0;
    grains_.add(x, y, vx, 0.0, d, model_.rho_s, false);
  }
  grains_changed();
}

void World::grains_changed() {
  neighbors_.rebuild(grains_);
  if (fluid_) fluid_->set_grains(grains_);
  // Accelerations at the current state, so the first step starts from consistent forces.
  forces_only(true, true, true, true);
  update_bed();
}

void World::forces_only(bool gravity, bool contacts, bool walls, bool fluid) {
  Grains& g = grains_;
  std::fill(g.ax.begin() + g.n_fixed, g.ax.end(), 0.0);
  std::fill(g.ay.begin() + g.n_fixed, g.ay.end(), gravity ? -model_.gravity : 0.0);
  if (contacts) add_contact_forces(model_, neighbors_, g);
  if (walls) add_wall_forces(model_, g);
  if (fluid && fluid_) {
    // The tally of a diagnostic pass must not reach the profile: tally into a copy.
    WindProfile scratch = *wind_;
    fluid_->add(g, scratch);
  } else if (fluid_) {
    fluid_->set_other_accel(g);  // the next exponential step's trapezoid starts from these
  }
}

// Runs at every neighbour-list rebuild (inside a step, after the move) and at each output time
// (between steps), never as a pass of its own. A NaN or infinity from any force (contacts, walls,
// drag, lift) shows first in the acceleration, which every step carries into the velocity and
// position of the next: the checks go in that order so the message names the earliest cause. In
// both places g.ax/g.ay hold the accelerations computed by the last completed step (steps_).
// A branch-free screen first (it vectorizes, so the guard stays a small fraction of the rebuild it
// rides on); the grain-by-grain search for the message runs only when the screen fails.
void World::check_at(long step, double t) const {
  const Grains& g = grains_;
  {
    const double big = std::numeric_limits<double>::max(), w = model_.width, top = model_.height;
    const double *x = g.x.data(), *y = g.y.data(), *vx = g.vx.data(), *vy = g.vy.data();
    const double *ax = g.ax.data(), *ay = g.ay.data(), *d = g.d.data();
    int bad = 0;  // |v| <= big is false for NaN and infinities
#pragma omp simd reduction(| : bad)
    for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
      bad |= !(std::abs(ax[i]) <= big) | !(std::abs(ay[i]) <= big) | !(std::abs(vx[i]) <= big) |
             !(std::abs(vy[i]) <= big) | !(x[i] >= 0) | !(x[i] < w) | !(y[i] >= -d[i]) |
             !(y[i] <= top + d[i]);
    }
    if (!bad) return;
  }
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    const long id = static_cast<long>(i);
    if (!std::isfinite(g.ax[i]) || !std::isfinite(g.ay[i])) {
      std::ostringstream s;
      s << "acceleration is not finite (ax = " << g.ax[i] << ", ay = " << g.ay[i]
        << " m/s^2 from the forces of step " << steps_ << ")";
      throw NumericalError(step, t, id, s.str());
    }
    if (!std::isfinite(g.x[i]) || !std::isfinite(g.y[i]))
      throw NumericalError(step, t, id, "position is not finite");
    if (!std::isfinite(g.vx[i]) || !std::isfinite(g.vy[i]))
      throw NumericalError(step, t, id, "velocity is not finite");
    if (g.y[i] < -g.d[i] || g.y[i] > model_.height + g.d[i]) {
      std::ostringstream s;
      s << "left the domain through the " << (g.y[i] < 0 ? "bottom" : "top")
        << " wall (y = " << g.y[i]
        << " m); the contact stiffness may be too low for the impact speeds, or dt too large";
      throw NumericalError(step, t, id, s.str());
    }
    if (!(g.x[i] >= 0 && g.x[i] < model_.width)) {
      std::ostringstream s;
      s << "outside the periodic box along x (x = " << g.x[i] << " m, L_x = " << model_.width
        << " m)";
      throw NumericalError(step, t, id, s.str());
    }
  }
}

std::string wall_rescue_warning(const Model& model, long rescues, double fastest) {
  if (rescues == 0) return "";
  const double d = model.d_mean;
  std::ostringstream s;
  s.precision(3);
  s << rescues << " wall impact" << (rescues == 1 ? " was" : "s were")
    << " too fast for the wall's spring (up to " << fastest
    << " m/s; for a D_mean grain the spring stops at most " << d / model.peak_per_speed_bottom
    << " m/s at the bottom wall and " << d / model.peak_per_speed_top
    << " m/s at the top one before the grain sinks past its diameter) and "
    << (rescues == 1 ? "was resolved as a hard-wall collision"
                     : "were resolved as hard-wall collisions")
    << " with the wall's restitution; a larger contact.stiffness keeps such impacts on the spring";
  return s.str();
}

double World::flux() const {
  double sum = 0;
  for (std::size_t i = grains_.n_fixed; i < grains_.size(); ++i)
    sum += grains_.m[i] * grains_.vx[i];
  return sum / model_.area;
}

double World::flux_above_bed() const {
  const double h0 = this->h0();
  double sum = 0;
  for (std::size_t i = grains_.n_fixed; i < grains_.size(); ++i)
    if (grains_.y[i] > h0) sum += grains_.m[i] * grains_.vx[i];
  return sum / model_.area;
}

int World::airborne() const {
  const double h0 = this->h0();
  int n = 0;
  for (std::size_t i = grains_.n_fixed; i < grains_.size(); ++i) n += grains_.y[i] > h0;
  return n;
}

double World::kinetic_energy() const {
  double e = 0;
  for (std::size_t i = grains_.n_fixed; i < grains_.size(); ++i)
    e += 0.5 * grains_.m[i] * (grains_.vx[i] * grains_.vx[i] + grains_.vy[i] * grains_.vy[i]);
  return e;
}

template <class Self, class Archive>
void World::transfer(Self& self, Archive& ar) {
  ar(self.grains_, self.neighbors_, self.wind_, self.fluid_, self.next_event_, self.next_perturb_,
     self.next_due_, self.rng_, self.effects_, self.t_, self.steps_, self.theta_, self.h0_,
     self.wind_interval_, self.touching_, self.last_wind_update_, self.settling_damping_,
     self.perturbations_, self.wall_rescues_, self.fastest_rescue_, self.last_rescue_step_,
     self.last_rescued_, self.ramp_t0_, self.ramp_t1_, self.ramp_from_, self.ramp_to_);
}

void World::save(StateWriter& out) const {
  transfer(*this, out);
}
void World::load(StateReader& in) {
  transfer(*this, in);
}

}  // namespace saltation
