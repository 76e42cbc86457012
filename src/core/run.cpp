#include "core/run.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/output.h"
#include "core/provenance.h"

namespace saltation {

Snapshot take_snapshot(const World& world, long frame, double q_tilde) {
  const Model& m = world.model();
  const Grains& g = world.grains();
  Snapshot s;
  s.frame = frame;
  s.t = world.time();
  s.theta = world.theta();
  s.u_star = world.u_star();
  // The live view can push theta past what the scene planned.
  s.u_star_max = std::max(s.u_star, m.wind_on ? m.shear_velocity(m.theta_max) : 0.0);
  s.q_tilde = q_tilde;
  s.h0 = world.h0();
  s.width = m.width;
  s.height = m.height;
  s.d_mean = m.d_mean;
  const std::size_t n = g.size();
  s.x.resize(n), s.y.resize(n), s.vx.resize(n), s.vy.resize(n), s.d.resize(n), s.fixed.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.x[i] = static_cast<float>(g.x[i]);
    s.y[i] = static_cast<float>(g.y[i]);
    s.vx[i] = static_cast<float>(g.vx[i]);
    s.vy[i] = static_cast<float>(g.vy[i]);
    s.d[i] = static_cast<float>(g.d[i]);
    s.fixed[i] = g.is_fixed(i);
  }
  if (const WindProfile* wind = world.wind()) {
    // Nodes of half a grain: fine enough to draw, coarse enough to copy cheaply.
    const double dy = 0.5 * m.d_mean;
    const int nodes = static_cast<int>(m.height / dy) + 1;
    // Bins of height dy; the value of bin k is drawn at node k (its lower edge).
    std::vector<double> conc(nodes, 0.0), mom(nodes, 0.0);
    const double cell = m.area * dy;
    for (std::size_t i = 0; i < n; ++i) {
      add_sphere_volume(conc, dy, g.y[i], g.d[i]);
      const int b = std::clamp(static_cast<int>(g.y[i] / dy), 0, nodes - 1);
      if (!g.is_fixed(i) && world.fluid())
        mom[b] += g.m[i] * world.fluid()->accel(g, *wind, i).drag_x / cell;
    }
    for (double& c : conc) c /= cell;
    for (int k = 0; k < nodes; ++k) {
      const double y = k * dy;
      s.profile_y.push_back(static_cast<float>(y));
      s.wind_u.push_back(static_cast<float>(wind->u(y)));
      s.wind_u_log.push_back(static_cast<float>(wind->u_log(y)));
      s.concentration.push_back(static_cast<float>(conc[k]));
      s.momentum.push_back(static_cast<float>(mom[k]));
    }
  }
  return s;
}

namespace {

// No frame due in a run of fixed length: the frames asked for (a [render] table, --frames,
// --trajectory) would be none, so it is bad input, like an empty render window
// (render.t_end <= render.t_start). Named by render.t_start when the window starts at or past
// the end, else by render.fps (too few frames a second for the window).
[[noreturn]] void refuse_no_frames(const Scene& sc, double frame_end) {
  const RenderSection& rs = sc.render;
  const bool at_end = rs.t_end < 0 || rs.t_end >= sc.run.duration;
  std::ostringstream end;
  end << frame_end << " s (" << (at_end ? "run.duration" : "render.t_end") << ")";
  std::ostringstream s;
  if (rs.t_start >= frame_end) {
    s << sc.where("render.t_start") << ": " << rs.t_start << " s is at or past the end of the "
      << "rendered time, " << end.str() << ": no frame would be drawn or recorded; allowed: "
      << "render.t_start < " << frame_end << " s";
  } else {
    const double window = frame_end - rs.t_start;
    s << sc.where("render.fps") << ": " << rs.fps << " frames/s over the " << window
      << " s from render.t_start = " << rs.t_start << " s to " << end.str() << " makes no frame ("
      << window * rs.fps << " frame intervals, rounded to 0); allowed: "
      << "render.fps >= " << 0.5 / window << " frames/s, or a longer window";
  }
  throw SceneError{s.str()};
}

}  // namespace

Run::Run(const Scene& scene, const RunOptions& options) : scene_(scene), options_(options) {
  model_ = resolve_model(scene_);  // throws SceneError, lift without drag among others
  // Frames 0 .. frame_limit_ - 1 are due, at render.t_start + k / render.fps; checked before the
  // bed is prepared.
  const RenderSection& rs = scene_.render;
  double frame_end = rs.t_end >= 0 ? rs.t_end : std::numeric_limits<double>::infinity();
  if (!options_.open_ended) frame_end = std::min(frame_end, scene_.run.duration);
  frame_limit_ = std::isfinite(frame_end)
                     ? static_cast<long>(std::llround((frame_end - rs.t_start) * rs.fps))
                     : std::numeric_limits<long>::max();
  if (options_.frames && frame_limit_ <= 0) refuse_no_frames(scene_, frame_end);
  warnings_ = scene_.warnings;
  if (scene_.grains.floor == Floor::kFlat && scene_.grains.count > 0) {
    warnings_.push_back(
        "grains.floor = flat: frictionless grains on a flat wall meet no sideways resistance, so "
        "the bed can slide under the wind and part of the flux is that sliding");
  }
  Grains grains = make_bed(scene_, model_, options.bed_cache, &bed_);
  // The bed is right either way (settled afresh when the cache could not be read), but the user
  // should know the cache is not doing its job.
  if (!bed_.cache_problem.empty()) warnings_.push_back("bed cache: " + bed_.cache_problem);
  // The bed settles in a world of its own, whose hard-wall collisions the run's count misses.
  if (bed_.wall_rescues > 0)
    warnings_.push_back(std::string("while the bed settled") +
                        (bed_.from_cache ? " (when this cached bed was made)" : "") + ": " +
                        wall_rescue_warning(model_, bed_.wall_rescues, bed_.fastest_wall_rescue));
  world_ = std::make_unique<World>(model_, std::move(grains));
  world_->release_triggers(scene_.trigger);
  recorder_ = std::make_unique<Recorder>(model_);
  if (window_at_end()) recorder_->set_window_start(0.0);
}

nlohmann::json Run::execute(const std::string& out_dir, const std::vector<SnapshotSink*>& sinks,
                            const std::function<void(const Progress&)>& progress) {
  namespace fs = std::filesystem;
  using clock = std::chrono::steady_clock;
  if (scene_.output.grains)
    grains_out_ = std::make_unique<GrainsWriter>((fs::path(out_dir) / "grains.csv").string());
  set_sinks(sinks);
  const double duration = scene_.run.duration;
  auto last_progress = clock::now(), last_checkpoint = clock::now();
  // Between steps (a step made, its outputs not yet due): the state a checkpoint holds.
  auto pause = [&] {
    if (stop_requested_ && stop_requested_()) {
      std::ostringstream what;
      what << "interrupted at t = " << world_->time() << " s (step " << world_->steps() << ") of "
           << duration << " s";
      interrupt(what.str());
      if (checkpoint_) write_checkpoint();
      return true;
    }
    if (checkpoint_ &&
        clock::now() - last_checkpoint > std::chrono::duration<double>(checkpoint_->every)) {
      write_checkpoint();
      last_checkpoint = clock::now();
    }
    if (progress && clock::now() - last_progress > std::chrono::milliseconds(500)) {
      last_progress = clock::now();
      const double wall = std::chrono::duration<double>(last_progress - *started_).count();
      progress({world_->time(), duration, world_->steps(), wall, world_->flux() / model_.q_unit,
                world_->airborne()});
    }
    return false;
  };
  try {
    if (!keep_at_ || advance_to(*keep_at_, pause)) {
      if (keep_at_) keep_state();
      advance_to(duration, pause);
    }
  } catch (const NumericalError& e) {
    fail(e.what());
  }
  for (SnapshotSink* s : sinks_) s->finish();
  sinks_.clear();
  return write_outputs(out_dir);
}

void Run::keep_state() {
  if (world_->events_acted() > 0)
    throw std::logic_error(
        "keep_state_at: an event has acted by t = " + std::to_string(world_->time()) + " s");
  kept_ = RunState{*world_, *recorder_, next_out_, next_prof_, next_frame_, ""};
  if (on_kept_) on_kept_(*kept_);
}

void Run::resume(const RunState& state) {
  const Grains& mine = world_->grains();
  const Grains& theirs = state.world.grains();
  if (started_ || theirs.size() != mine.size() || theirs.n_fixed != mine.n_fixed ||
      state.world.model().dt != model_.dt || state.world.model().seed != model_.seed)
    throw std::logic_error("resume: the state of " + state.origin + " is not this run's");
  if (scene_.output.grains)
    throw std::logic_error("resume: grains.csv would miss the time before the state");
  world_ = std::make_unique<World>(state.world);
  world_->replace_timeline(model_);
  recorder_ = std::make_unique<Recorder>(state.recorder);
  next_out_ = state.next_out;
  next_prof_ = state.next_prof;
  next_frame_ = state.next_frame;
  resumed_ =
      nlohmann::json{{"t", world_->time()}, {"steps", world_->steps()}, {"state_of", state.origin}};
}

bool Run::advance_to(double t, const std::function<bool()>& pause) {
  if (!started_) {
    started_ = std::chrono::steady_clock::now();
    if (!first_step_) first_step_ = world_->steps();  // (a checkpoint says where it was)
  }
  const double eps = 0.5 * model_.dt;  // a time is reached when within half a step
  World& w = *world_;
  for (;;) {
    if (!due()) return false;  // settled
    if (w.time() + eps >= t) return true;
    w.step();
    if ((w.steps() & 63) == 0 && pause && pause()) return false;
  }
}

bool Run::due() {
  World& w = *world_;
  Recorder& rec = *recorder_;
  const double eps = 0.5 * model_.dt;
  const double out_dt = scene_.run.output_interval;
  const double prof_dt = model_.measure.profile_interval;
  const RenderSection& rs = scene_.render;
  const double frame_dt = 1.0 / rs.fps;
  if (w.time() + eps >= static_cast<double>(next_out_) * out_dt) {
    w.check();
    rec.sample(w);
    if (grains_out_) grains_out_->write(w);
    ++next_out_;
    if (scene_.run.stop_when_settled && !options_.open_ended &&
        rec.settled_for(scene_.run.settle_window))
      return false;
  }
  if (w.time() + eps >= rec.window_start() + static_cast<double>(next_prof_) * prof_dt) {
    rec.sample_profiles(w);
    ++next_prof_;
  }
  if (next_frame_ < frame_limit_ &&
      w.time() + eps >= rs.t_start + static_cast<double>(next_frame_) * frame_dt) {
    if (!sinks_.empty()) {
      const double qt = w.flux() / model_.q_unit;
      // At the frame's nominal time, reached within half a step like every time here: both
      // w.time() and k / fps can fall a round-off short of a caption's t.
      const std::string caption =
          caption_at(scene_, rs.t_start + static_cast<double>(next_frame_) * frame_dt + eps);
      for (SnapshotSink* sink : sinks_) {
        Snapshot snap = take_snapshot(w, next_frame_, qt);
        snap.caption = caption;
        sink->consume(std::move(snap));
      }
    }
    ++next_frame_;
  }
  return true;
}

void Run::fail(const std::string& error) {
  error_ = error;
}
void Run::interrupt(const std::string& why) {
  interruption_ = why;
}

nlohmann::json Run::write_outputs(const std::string& out_dir) {
  namespace fs = std::filesystem;
  if (window_at_end()) recorder_->set_window_start(0.4 * world_->time());
  write_timeseries((fs::path(out_dir) / "timeseries.csv").string(), recorder_->samples());
  write_profiles((fs::path(out_dir) / "profiles.csv").string(), recorder_->profiles());
  nlohmann::json doc = summary();
  for (const auto& [key, value] : extra_.items()) doc[key] = value;
  write_json((fs::path(out_dir) / "summary.json").string(), doc);
  return doc;
}

std::string Run::window_warning(const SaturatedFlux& sat) const {
  std::ostringstream s;
  s << "the measurement window [measure.start = " << scene_.measure.start
    << " s, t_end = " << world_->time() << " s] holds " << sat.samples << " flux sample"
    << (sat.samples == 1 ? "" : "s");
  if (sat.samples == 0)
    s << ": no saturated flux is measured (q_tilde is null); set measure.start before the end";
  else
    s << " in " << sat.blocks << " block: the saturated flux has no error bar (error is null)";
  return s.str();
}

nlohmann::json Run::summary() const {
  using nlohmann::json;
  const double wall_seconds =
      wall_before_ +
      (started_
           ? std::chrono::duration<double>(std::chrono::steady_clock::now() - *started_).count()
           : 0.0);
  const std::string& error = error_;
  const std::string& interruption = interruption_;
  const World& w = *world_;
  const Grains& g = w.grains();
  const SaturatedFlux sat = recorder_->saturated_flux();
  const auto ts = recorder_->settling_time();
  // The run's own steps: a resumed run did not make those before its state.
  const double particle_steps =
      static_cast<double>(g.mobile()) * static_cast<double>(w.steps() - first_step_.value_or(0));
  json j;
  j["scene"] = scene_.name;
  j["source"] = scene_.source;
  j["version"] = SALTATION_VERSION;
  j["commit"] = provenance().commit;
  j["build_type"] = provenance().build_type;
  j["status"] = !error.empty() ? "failed" : !interruption.empty() ? "interrupted" : "ok";
  if (!error.empty()) j["error"] = error;
  if (!interruption.empty()) j["interrupted"] = interruption;  // t_end says how far it got
  j["parameters"] = {
      {"u_star", model_.u_star},
      {"theta", model_.theta},
      {"theta_final", w.theta()},
      {"dt", model_.dt},
      {"dt_over_t_c", model_.dt / model_.t_contact},
      {"t_c", model_.t_contact},
      {"k_hat", scene_.contact.stiffness},
      {"k", model_.grain.k},
      {"gamma", model_.grain.gamma},
      {"gamma_wall", model_.bottom.gamma},
      {"gamma_top", model_.top.gamma},
      {"restitution", model_.restitution},
      {"restitution_wall", model_.restitution_bottom},
      {"restitution_top", model_.restitution_top},
      {"t_c_wall", model_.t_contact_bottom},
      {"damping", model_.damping == Damping::kFull ? "full" : "normal"},
      {"contact_mass", model_.mass == ContactMass::kReduced ? "reduced" : "own"},
      {"N", g.mobile()},
      {"N_floor", g.n_fixed},
      {"seed", scene_.run.seed},
      {"d_mean", model_.d_mean},
      {"width", model_.width},
      {"height", model_.height},
      {"area", model_.area},
      {"q_unit", model_.q_unit},
      {"floor", scene_.grains.floor == Floor::kRough ? "rough" : "flat"},
      {"stop_flux", model_.measure.stop_flux},
      {"output_interval", scene_.run.output_interval},
  };
  j["effects"] = w.effects();
  j["warnings"] = warnings_;
  j["bed"] = {{"from_cache", bed_.from_cache},
              {"cache_file", bed_.cache_file},
              {"settle_time", bed_.settle_time},
              {"settle_steps", bed_.settle_steps},
              {"wall_rescues", bed_.wall_rescues}};
  // No samples after measure.start: no saturated flux (not 0 +- 0). Fewer than two blocks: a
  // mean without an error bar.
  const char* window = sat.samples == 0 ? "empty" : sat.blocks < 2 ? "too short" : "ok";
  j["saturated_flux"] = {{"q_tilde", sat.samples > 0 ? json(sat.mean) : json(nullptr)},
                         {"error", sat.blocks >= 2 ? json(sat.error) : json(nullptr)},
                         {"t_start", sat.t_start},
                         {"t_end", sat.t_end},
                         {"samples", sat.samples},
                         {"blocks", sat.blocks},
                         {"window", window}};
  if (sat.blocks < 2) j["warnings"].push_back(window_warning(sat));
  if (w.wall_rescues() > 0) j["warnings"].push_back(w.wall_rescue_warning());
  j["settled"] = ts.has_value();
  j["settling_time"] = ts ? json(*ts) : json(nullptr);
  j["perturbations"] = w.perturbations();
  j["t_end"] = w.time();
  j["steps"] = w.steps();
  j["neighbor_rebuilds"] = w.neighbors().builds();
  if (resumed_) j["resumed_from"] = *resumed_;
  if (!restarts_.empty()) j["checkpoint_restarts"] = restarts_;
  j["wall_seconds"] = wall_seconds;
  j["particle_steps_per_second"] = wall_seconds > 0 ? particle_steps / wall_seconds : 0.0;
  return j;
}

}  // namespace saltation
