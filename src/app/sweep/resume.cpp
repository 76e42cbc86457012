#include "app/sweep/resume.h"

#include <cstdio>
#include <string>

#include "app/sweep/run_folder.h"
#include "core/errors.h"
#include "core/provenance.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

int survey_runs(const Plan& plan, const std::vector<RunSpec>& runs, const Shard& shard,
                const fs::path& dir, bool quiet, Survey& survey) {
  int unfingerprinted = 0;
  const std::string scene_print = fingerprint_hex(plan.scene_text);
  for (const RunSpec& r : runs) {
    if (r.index % shard.count != shard.index) continue;
    survey.mine.push_back(&r);
    const fs::path final_dir = dir / r.rel;
    const RunRecord record = read_record(final_dir);
    if (record.state == RunRecord::kDamaged && !quiet)
      std::fprintf(stderr, "saltation sweep: %s: %s; it is made again (the folder is set aside)\n",
                   final_dir.c_str(), record.why.c_str());
    if (record.state == RunRecord::kFinished) {
      const auto& info = record.info;
      if (!info->contains("identity") || (*info)["identity"] != r.identity()) {
        std::fprintf(
            stderr,
            "saltation sweep: %s holds a finished run of another plan (its run.json differs); "
            "use another --out, or remove it\n",
            final_dir.c_str());
        return kExitBadInput;
      }
      // The same plan over an edited base scene (a resumed sweep reads the scene anew): its
      // runs would mix with the old ones without a word.
      const std::string made_from = info->value("scene_fingerprint", "");
      if (made_from.empty()) {
        ++unfingerprinted;
      } else if (made_from != scene_print) {
        std::fprintf(stderr,
                     "saltation sweep: %s was made from another text of the base scene %s "
                     "(fingerprint %s, now %s): the scene changed since; restore it, use another "
                     "--out, or remove the run\n",
                     final_dir.c_str(), plan.scene.c_str(), made_from.c_str(), scene_print.c_str());
        return kExitBadInput;
      }
      ++survey.skipped;
    } else {
      survey.todo.push_back(&r);
      survey.planned += r.duration;
    }
  }
  if (unfingerprinted > 0 && !quiet)
    std::fprintf(stderr,
                 "saltation sweep: warning: %d finished runs in %s carry no fingerprint of the "
                 "base scene they were made from (made before it was recorded); they are reused "
                 "as they are\n",
                 unfingerprinted, dir.c_str());
  return kExitOk;
}

}  // namespace saltation::sweep
