// The scene: everything a run is told, as read from a TOML file (plus --set overrides).
// Every field has its unit and its default here; scene.cpp reads, checks and resolves it.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.h"

namespace saltation {

/// The largest Shields number a scene, an [[event]], a plan or a live session may ask for. At
/// theta ~ 1 the wind's stress equals the submerged weight of a layer of grains: the bed surface
/// moves as a whole (sheet flow), and the model's premises (a bed at rest under saltating grains,
/// h0 its highest resting grain) are gone. 10 leaves room to look past that and stays far below
/// where the step breaks (the small test bed runs 0.5 s at theta = 1000, with grains reflected
/// by the floor at 35 m/s, and fails at 1e4; 1e308 gave NaN forces at the first step).
inline constexpr double kMaxShields = 10;

enum class DragLaw { kCheng, kDurst, kNone };
// How a step integrates the drag: exact relaxation of the relative velocity, or inside Verlet.
enum class DragIntegrator { kExponential, kExplicit };
// The precision of the drag law's C_d|v_r| and the lift's direction (single: Cheng only).
enum class DragPrecision { kDouble, kSingle };
enum class Damping { kNormal, kFull };      // dashpot on v_n (paper Eq. 9) or on the full v_ij
enum class ContactMass { kOwn, kReduced };  // per-mass law of the paper, or momentum-conserving
enum class Floor { kRough, kFlat };         // frozen grain layer on the wall, or the bare wall
enum class TriggerStart { kRest, kWind };   // trigger grains dropped at rest, or at the local wind
enum class EventKind { kPerturb, kShields, kCaption };

/// One entry of the scene's timeline. A caption event has no physical effect: it only names
/// the text drawn on the frames from t on (see caption_at).
struct Event {
  EventKind kind = EventKind::kPerturb;
  double t = 0;             // s, when it happens (start of a ramp, first frame of a caption)
  double t_end = -1;        // s, end of a Shields ramp or of a caption; < t: a step change at t
                            // (shields), or until the next caption or the end of the run (caption)
  double shields = 0;       // new Shields number (kShields)
  double probability = -1;  // for this event; < 0: perturbation.probability
  std::string caption;      // text to show (kCaption); "" clears the caption
};

/// A grain given explicitly in the scene ([[grain]]).
struct GrainSpec {
  double x = 0, y = 0;    // m, centre
  double vx = 0, vy = 0;  // m/s
  double d = 0;           // m, diameter (0: grains.d_mean)
  bool fixed = false;     // immobile (part of the floor)
};

struct RunSection {
  double duration = 1.0;          // s of simulated time
  double dt = 0;                  // s; 0: dt_fraction * t_c
  double dt_fraction = 1.0 / 20;  // dt = t_c * dt_fraction when dt is 0
  std::uint64_t seed = 1;
  double output_interval = 0.01;  // s between time-series rows (and grains.csv records)
  double gravity = 9.81;  // m/s^2 (0 = off; the stiffness scale k_hat g0 / D keeps g0 = 9.81)
  bool stop_when_settled = false;  // end the run once the flux has stopped for settle_window
  double settle_window = 0.5;      // s the flux must stay stopped to count as settled
  double skin = 0.3;      // neighbour-list skin in D_mean (a speed knob: changes only round-off)
  int dilute_steps = 20;  // > 0: grains that would cross half the skin within this many
                          // steps leave the Verlet list (its dilute phase; a speed knob:
                          // changes only round-off); 0: a plain Verlet list (the default
                          // is chosen by instruction counts in saturated transport, README)
  // Dashpots calibrated to the step, so that a collision's restitution averaged over where the
  // contact starts within a step is the model's (velocity Verlet loses O((gamma dt)^2) of it).
  bool calibrate_damping = false;
  // Numerical preset: "draft", "standard" or "reference" (docs/accuracy.md) sets dt_fraction,
  // wind.update_interval and wind.grid where the scene and --set do not; "" is standard.
  std::string preset;
};

struct DomainSection {
  double width = 250;  // in D_mean (periodic in x)
  double height = 75;  // in D_mean (top wall)
};

struct GrainsSection {
  int count = 500;         // generated mobile grains (0 = none; [[grain]] entries add to these)
  double d_mean = 200e-6;  // m
  double d_sigma = 0.15;   // relative standard deviation (truncated to [0.5, 1.5] d_mean)
  double density = 2650;   // kg/m^3
  Floor floor = Floor::kRough;
  std::optional<std::uint64_t> bed_seed;  // seed of the deposited bed; default run.seed
  std::vector<GrainSpec> explicit_grains;
};

struct TriggerSection {
  int count = 10;          // grains released above the bed at t = 0 (added to grains.count)
  double height_min = 5;   // in D_mean above h0
  double height_max = 30;  // in D_mean above h0
  TriggerStart start = TriggerStart::kRest;
};

struct ContactSection {
  double stiffness = 1e5;             // k_hat = k D_mean / g (dimensionless)
  std::optional<double> restitution;  // grain-grain e; replaces the paper's gamma/sqrt(k) ratio
  std::optional<double> wall_restitution;  // bottom wall e; replaces gamma_w/sqrt(k)
  Damping damping = Damping::kNormal;
  ContactMass mass = ContactMass::kOwn;
};

struct WindSection {
  bool enabled = false;  // true when the scene has a [wind] table
  double shields = 0.1;  // theta
  bool feedback = true;  // grain-stress feedback on the profile
  DragLaw drag = DragLaw::kCheng;
  // exponential: the relative velocity relaxes exactly over a step (stable for any dt * beta);
  // explicit: drag inside velocity Verlet like the other forces (unstable for dt * beta > ~2).
  DragIntegrator drag_integrator = DragIntegrator::kExponential;
  // single: the Cheng law's C_d|v_r| in float (5e-7 relative), twice the grains per vector.
  DragPrecision drag_precision = DragPrecision::kDouble;
  double lift = 0;  // c_l in C_l = c_l C_d (0 = off; the paper uses 0.425)
  // Drag and lift on the exposed cap of a grain whose centre is at or below h0 and whose top is
  // above it: f times the law with the wind averaged over the cap (docs/model.md; needs drag).
  bool exposure = false;
  double relaxation = 1e-3;     // s, T_w: relaxation time of the grain stress seen by the profile
  int update_interval = 10;     // steps between rebuilds of h0 and the profile
  double grid = 0.25;           // height-grid spacing of the profile in D_mean
  double kappa = 0.4;           // von Karman constant
  double roughness = 1.0 / 30;  // y0 in D_mean
};

struct FluidSection {
  double density = 1.174;        // kg/m^3
  double viscosity = 1.8702e-5;  // kg/(m s)
};

struct PerturbationSection {
  double probability = 0;  // c: chance that a surface grain is lifted (0 = off)
  double interval = 1.0;   // s between perturbations
  double lift_height = 1;  // in D_mean
};

struct MeasureSection {
  double start = -1;               // s, start of the stationary window; < 0: 0.4 * run.duration
  double profile_interval = 1e-3;  // s between profile samples in the window
  double profile_bin = 0.5;        // height bin of the profiles, in D_mean
  int blocks = 10;                 // blocks for the error bar of the saturated flux
  double stop_flux = 1e-4;         // q~ below which (with no grain above h0) the flux has stopped
};

struct OutputSection {
  bool grains = false;  // write grains.csv
};

/// The words render.color_by and render.overlays take.
inline const std::vector<std::string> kColorByNames = {"speed", "vx", "vy", "height"};
inline const std::vector<std::string> kOverlayNames = {"wind", "concentration", "momentum", "h0"};

/// The render table (consumed by the renderer; present when the scene has [render]).
struct RenderSection {
  bool enabled = false;
  double fps = 30;                    // frames per simulated second (the sampling)
  double playback_fps = 30;           // frames per second of the movie: fps / playback_fps is the
                                      // slow-motion factor
  double trails = 0;                  // s of fading trail behind each moving grain; 0: none
  std::string title;                  // drawn at the top left of every frame; empty for none
  int width = 1920, height = 576;     // pixels
  std::string color_by = "speed";     // speed, vx, vy, height
  std::vector<std::string> overlays;  // wind, concentration, momentum, h0
  std::string movie;                  // file name in the output folder; empty for none
  double color_min = 0, color_max = -1;  // colour range; max < min means automatic
  double t_start = 0, t_end = -1;        // s, window of rendered time; t_end < 0: to the end
  // Camera window in D_mean; view_width <= 0 means the whole domain.
  double view_x = 0, view_y = 0, view_width = 0, view_height = 0;
};

/// A whole scene.
struct Scene {
  std::string name;    // from the file name unless [scene] name is given
  std::string source;  // path of the file it came from
  RunSection run;
  DomainSection domain;
  GrainsSection grains;
  TriggerSection trigger;
  ContactSection contact;
  WindSection wind;
  FluidSection fluid;
  PerturbationSection perturbation;
  MeasureSection measure;
  OutputSection output;
  RenderSection render;
  std::vector<Event> events;

  // What the reader noticed that is allowed but may be a mistake (a file that may have been cut
  // short); the run adds them to its warnings (summary.json and stderr).
  std::vector<std::string> warnings;

  // Where each key given in the file stood ("wind.shields" -> line), for messages about values
  // that can only be checked once the model is resolved (a dt past the stability limit, ...).
  std::map<std::string, int> key_lines;
  /// "file:line: key" for messages (line omitted when the key was not in the file).
  std::string where(const std::string& key) const;
};

/// A bad scene: the message names the file, line and key; the program exits with status 2.
struct SceneError : InputError {
  using InputError::InputError;
};

/// Reads a scene file and applies "key=value" overrides; throws SceneError on any bad input.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

/// Parses a scene from TOML text (tests; a sweep, from the text it read once); `path` only names
/// it in messages.
Scene parse_scene(const std::string& toml_text, const std::string& path,
                  const std::vector<std::string>& overrides = {});

/// The caption of the scene's timeline in force at time t (s); "" when none. A caption event
/// shows from its t (inclusive) until its t_end, or without t_end until the next caption event
/// starts (or the run ends); where shown windows overlap, the one that started last wins.
std::string caption_at(const Scene& scene, double t);

/// The mobile grains a run of the scene moves: grains.count, the explicit grains that are not
/// fixed, and the trigger grains (what the cost of a step grows with; summary.json's N).
int mobile_grain_count(const Scene& scene);

/// Whether render.movie names a format the movie writer makes: .mp4, .mkv, .mov or .gif (any
/// case). The scene reader refuses others, so a bad name never gets as far as ffmpeg.
bool movie_format_supported(const std::string& file);

}  // namespace saltation
