// The simulation core: grains, contacts, walls and, when the scene has wind, the fluid forces and
// the wind profile. step() advances one velocity Stoermer-Verlet step; the effects a scene does not
// name are not built and cost nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/fluid.h"
#include "core/grains.h"
#include "core/model.h"
#include "core/neighbors.h"
#include "core/rng.h"
#include "core/wind.h"

namespace saltation {

/// What a summary says of `rescues` wall impacts too fast for the wall's spring, the fastest at
/// `fastest` m/s ("" when there were none): World's during a run, the bed's while it settled.
std::string wall_rescue_warning(const Model& model, long rescues, double fastest);

class World {
 public:
  /// Builds the model's effects around the given grains (a deposited bed and/or the scene's
  /// explicit grains); trigger grains are added by release_triggers().
  World(const Model& model, Grains grains);

  /// Advances one time step.
  void step();

  /// Drops trigger.count grains above the bed (at rest, or moving with the local wind).
  void release_triggers(const TriggerSection& trigger);
  /// Lifts each resting surface grain by lift_height with the given probability; returns how many.
  int perturb(double probability);
  /// Sets a new Shields number now (and ends any ramp in progress).
  void set_shields(double theta);
  /// Puts the timeline of `other` (its events and the Shields range they reach) in place of this
  /// world's (for a copy of this world that goes on as another scene, one that differs from this
  /// only in its events: Run::resume). Allowed only while no event has acted and when every new
  /// event lies ahead; std::logic_error else.
  void replace_timeline(const Model& other);
  /// Effects switched on the running world (model().effects follows). Lift (c_l, 0 = off) and
  /// feedback need a drag law (std::invalid_argument without); switching feedback starts the
  /// profile's relaxed grain stress again from zero. The periodic perturbation (probability 0 =
  /// off) comes first one interval from now.
  void set_lift(double c_l);
  void set_feedback(bool on);
  void set_periodic_perturbation(double probability, double interval);
  /// Adds a viscous damping -c v to every mobile grain (only to settle a deposited bed).
  void set_settling_damping(double c) { settling_damping_ = c; }
  /// Recomputes h0 from the grains (and the wind profile when there is wind) right now.
  void update_bed();
  /// Recomputes h0 from the grains without touching the wind (for measurements of wind-free runs).
  void refresh_bed_height();
  /// Throws NumericalError if a grain's acceleration, velocity or position is not finite or it
  /// has left the domain (y beyond a wall by more than its diameter, x outside [0, L_x)). Runs
  /// at every neighbour-list rebuild and at each output time; inside a step the guard names the
  /// step being computed (steps() + 1).
  void check() const { check_at(steps_, t_); }

  // State.
  const Grains& grains() const { return grains_; }
  Grains& grains_mutable() { return grains_; }
  const Model& model() const { return model_; }
  const NeighborList& neighbors() const { return neighbors_; }
  const WindProfile* wind() const { return wind_ ? &*wind_ : nullptr; }
  const FluidForces* fluid() const { return fluid_ ? &*fluid_ : nullptr; }
  double time() const { return t_; }
  long steps() const { return steps_; }
  double theta() const { return theta_; }
  double u_star() const { return model_.shear_velocity(theta_); }
  /// Bed height h0 (m): the wind's (after the 0.1 u* rule) when there is wind.
  double h0() const { return wind_ ? wind_->h0() : h0_; }
  /// Steps between rebuilds of h0 and the wind profile (wind.update_interval).
  int wind_interval() const { return wind_interval_; }
  /// Names of the effects built into the step, in the order the step applies them.
  const std::vector<std::string>& effects() const { return effects_; }
  /// Events of the model's timeline that have acted so far.
  std::size_t events_acted() const { return next_event_; }
  /// Number of perturbations applied so far (periodic and scheduled), and grains they lifted.
  int perturbations() const { return perturbations_; }
  /// Impacts on a wall too fast for its spring (the grain would sink past its diameter, or pass
  /// the wall within a step), resolved as hard-wall collisions with the wall's restitution; and
  /// the fastest such impact's normal speed (m/s).
  long wall_rescues() const { return wall_rescues_; }
  double fastest_wall_rescue() const { return fastest_rescue_; }
  /// What the run's summary says of them ("" when there were none).
  std::string wall_rescue_warning() const {
    return saltation::wall_rescue_warning(model_, wall_rescues_, fastest_rescue_);
  }

  // Measurements of the current state.
  double flux() const;            // q = (1/A) sum m v_x over mobile grains, kg/(m s)
  double flux_above_bed() const;  // the same over grains with centre above h0
  int airborne() const;           // mobile grains with centre above h0
  double kinetic_energy() const;  // J, mobile grains
  /// Recomputes all accelerations at the current state with only the named parts (for tests):
  /// "gravity", "contacts", "walls", "fluid" (drag and lift together). Does not advance time.
  void forces_only(bool gravity, bool contacts, bool walls, bool fluid);

  /// The evolving state, for a checkpoint (state_io.h): load() into a world built from the same
  /// model restores it exactly, so that the steps after it are those the saved world would have
  /// made. The model is not in it (it is the scene's): effects switched on a running world
  /// (the live session) are not saved.
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  template <class Self, class Archive>
  static void transfer(Self& self, Archive& ar);
  void move_grains();
  void hard_wall_collisions();
  void start_forces();
  void add_settling_damping();
  void finish_velocities();
  // h0 and the wind profile from the grains the step's contact pass flagged as touching.
  void update_wind();
  // h0 from the resting grains, and the wind profile at that h0.
  void set_bed(const std::vector<std::uint8_t>& resting);
  void apply_due_events();
  void grains_changed();
  void list_effects();
  void schedule();
  void check_at(long step, double t) const;

  Model model_;
  Grains grains_;
  NeighborList neighbors_;
  std::optional<WindProfile> wind_;
  std::optional<FluidForces> fluid_;
  // The timeline: the model's events (model_.effects.events, by time) and the periodic
  // perturbation. The step compares t with next_due_ only.
  std::size_t next_event_ = 0;
  double next_perturb_ = 0;  // s; infinity without a periodic perturbation
  double next_due_ = 0;      // s, the earlier of the next event and the next perturbation
  Rng rng_;
  std::vector<std::string> effects_;
  double t_ = 0;
  long steps_ = 0;
  double theta_ = 0;
  double h0_ = 0;
  int wind_interval_ = 1;
  std::vector<std::uint8_t> touching_;  // grains touching another, flagged before a wind update
  double last_wind_update_ = 0;
  double settling_damping_ = 0;
  int perturbations_ = 0;
  long wall_rescues_ = 0;
  double fastest_rescue_ = 0;              // m/s
  long last_rescue_step_ = -1;             // the step of the last hard-wall collisions
  std::vector<std::size_t> last_rescued_;  // and the grains they reflected
  // A Shields ramp in progress: theta goes linearly from ramp_from_ at ramp_t0_ to ramp_to_ at
  // ramp_t1_.
  double ramp_t0_ = 0, ramp_t1_ = -1, ramp_from_ = 0, ramp_to_ = 0;
  std::vector<double> step_x_, step_y_;  // m, the step's displacement of each grain (scratch)
};

}  // namespace saltation
