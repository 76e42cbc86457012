// A run's checkpoints: its state between two steps written to a file, so that a run killed (or
// cut off at the end of a session) goes on from there instead of from its start; and a kept
// RunState (a sweep's hold) written the same way, for the runs of later processes. The file is
// whole or absent (written atomically), and is read back only by the build that wrote it and
// only for the run it names: a restored run then makes the very steps the killed one would have.
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/atomic_file.h"
#include "core/provenance.h"
#include "core/run.h"
#include "core/state_io.h"

namespace saltation {

namespace {

// The first line names the file and its layout; the layout's number changes with any change to
// what the classes' transfer() lists (a build of another commit is refused anyway).
constexpr std::string_view kMagic = "saltation checkpoint 1\n";
constexpr std::string_view kEnd = "end of checkpoint";

// What a run's checkpoint holds besides its world and recorder, listed once for writing and
// reading: where it stood, the wall time of its pieces so far, where it went on from, and the
// summary's account of its bed (the settling or the cache read its first piece did).
struct RunPieces {
  double t = 0;
  long steps = 0, next_out = 0, next_prof = 0, next_frame = 0, first_step = 0;
  double wall = 0;
  std::string resumed, restarts;  // JSON ("" : not resumed from a hold)
  BedInfo bed;
  std::vector<std::string> warnings;
};

template <class Self, class Archive>
void transfer(Self& p, Archive& ar) {
  ar(p.t, p.steps, p.next_out, p.next_prof, p.next_frame, p.first_step, p.wall, p.resumed,
     p.restarts, p.bed.from_cache, p.bed.cache_file, p.bed.settle_time, p.bed.settle_steps,
     p.bed.cache_problem, p.bed.wall_rescues, p.bed.fastest_wall_rescue, p.warnings);
}

// The end marker, then the end of the bytes: a file that is longer, or whose parts do not line up.
void read_end(StateReader& in) {
  std::string end;
  in(end);
  if (end != kEnd || !in.at_end()) in.fail("its end is not where it should be");
}

// Writes the header (this build, the tag) and the body atomically.
void write_state_file(const std::string& path, const std::string& tag, const StateWriter& body) {
  StateWriter head;
  head(provenance().commit, provenance().build_type, tag);
  write_file_atomically(path, [&](std::FILE* f) {
    auto put = [&](std::string_view s) {
      return std::fwrite(s.data(), 1, s.size(), f) == s.size();
    };
    return put(kMagic) && put(head.bytes()) && put(body.bytes());
  });
}

// The file's bytes after its first line, or why not: no file, not a checkpoint.
std::string read_state_file(const std::string& path, std::string& bytes) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return "no checkpoint at " + path;
  std::ostringstream read;
  read << file.rdbuf();
  bytes = read.str();
  if (bytes.compare(0, kMagic.size(), kMagic) != 0) return path + " is no checkpoint of this kind";
  bytes.erase(0, kMagic.size());
  return "";
}

// Reads the header: "" when this build wrote the file for `tag`, else why not.
std::string check_header(StateReader& in, const std::string& path, const std::string& tag) {
  std::string commit, build_type, its_tag;
  in(commit, build_type, its_tag);
  if (commit != provenance().commit || build_type != provenance().build_type)
    return path + " was written by build " + commit + " (" + build_type + "), this is " +
           provenance().commit + " (" + provenance().build_type + ")";
  if (its_tag != tag) return path + " is the checkpoint of " + its_tag + ", not of " + tag;
  return "";
}

}  // namespace

std::optional<StateFileHeader> read_state_header(const std::string& path) {
  std::string bytes;
  if (!read_state_file(path, bytes).empty()) return std::nullopt;
  try {
    StateReader in(bytes, path);
    StateFileHeader h;
    in(h.commit, h.build_type, h.tag, h.t);  // t: the first thing after a run's header
    return h;
  } catch (const StateError&) {
    return std::nullopt;
  }
}

void save_state(const RunState& state, const std::string& path, const std::string& tag) {
  StateWriter out;
  out(state.world, state.recorder, state.next_out, state.next_prof, state.next_frame, state.origin,
      std::string(kEnd));
  write_state_file(path, tag, out);
}

std::string load_state(const std::string& path, const std::string& tag, RunState& state) {
  std::string bytes;
  if (std::string why = read_state_file(path, bytes); !why.empty()) return why;
  try {
    StateReader in(bytes, path);
    if (std::string why = check_header(in, path, tag); !why.empty()) return why;
    RunState read = state;  // a damaged file leaves `state` as it was
    in(read.world, read.recorder, read.next_out, read.next_prof, read.next_frame, read.origin);
    read_end(in);
    state = std::move(read);
    return "";
  } catch (const StateError& e) {
    return std::string("damaged: ") + e.what();
  }
}

void Run::checkpoint_to(std::string path, std::string tag, double every) {
  if (!(every > 0)) throw std::invalid_argument("checkpoint_to: every must be > 0 s");
  if (scene_.output.grains || options_.frames)
    throw std::logic_error("checkpoint_to: a checkpoint does not hold the " +
                           std::string(scene_.output.grains ? "grains.csv rows" : "frames") +
                           " written before it");
  checkpoint_ = CheckpointPlan{std::move(path), std::move(tag), every};
}

void Run::write_checkpoint() {
  const RunPieces pieces{
      world_->time(),
      world_->steps(),
      next_out_,
      next_prof_,
      next_frame_,
      *first_step_,
      wall_before_ +
          std::chrono::duration<double>(std::chrono::steady_clock::now() - *started_).count(),
      resumed_ ? resumed_->dump() : std::string(),
      restarts_.dump(),
      bed_,
      warnings_};
  StateWriter out;
  transfer(pieces, out);
  out(*world_, *recorder_, std::string(kEnd));
  try {
    write_state_file(checkpoint_->path, checkpoint_->tag, out);
  } catch (const std::runtime_error& e) {
    if (!checkpoint_failed_)
      warnings_.push_back(std::string("a checkpoint was not written (the run went on): ") +
                          e.what());
    checkpoint_failed_ = true;
  }
}

std::string Run::restore_checkpoint(const std::string& path, const std::string& tag) {
  if (started_) throw std::logic_error("restore_checkpoint: the run has started");
  std::string bytes;
  if (std::string why = read_state_file(path, bytes); !why.empty()) return why;
  try {
    StateReader in(bytes, path);
    if (std::string why = check_header(in, path, tag); !why.empty()) return why;
    RunPieces p;
    transfer(p, in);
    // Into copies: a damaged file leaves this run as it was.
    auto world = std::make_unique<World>(*world_);
    auto recorder = std::make_unique<Recorder>(*recorder_);
    in(*world, *recorder);
    read_end(in);
    nlohmann::json restarts = nlohmann::json::parse(p.restarts);
    restarts.push_back({{"t", p.t}, {"steps", p.steps}});
    std::optional<nlohmann::json> resumed;
    if (!p.resumed.empty()) resumed = nlohmann::json::parse(p.resumed);
    world_ = std::move(world);
    recorder_ = std::move(recorder);
    next_out_ = p.next_out, next_prof_ = p.next_prof, next_frame_ = p.next_frame;
    first_step_ = p.first_step;
    wall_before_ = p.wall;
    resumed_ = std::move(resumed);
    restarts_ = std::move(restarts);
    bed_ = p.bed;
    warnings_ = p.warnings;
    return "";
  } catch (const StateError& e) {
    return std::string("damaged: ") + e.what();
  } catch (const nlohmann::json::exception& e) {
    return "damaged: " + path + ": " + e.what();
  }
}

}  // namespace saltation
