#include "app/sweep/run_folder.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace saltation::sweep {

bool is_temporary(const fs::path& p) {
  return p.filename().string().find(".tmp-") != std::string::npos;
}

std::optional<nlohmann::json> read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  try {
    nlohmann::json j;
    in >> j;
    return j;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

RunRecord read_record(const fs::path& final_dir) {
  std::error_code ec;
  if (!fs::exists(final_dir, ec)) return {};
  auto info = read_json(final_dir / "run.json");
  const auto summary = read_json(final_dir / "summary.json");
  if (info && summary) return {RunRecord::kFinished, "", std::move(info)};
  const char* file = !summary ? "summary.json" : "run.json";
  return {RunRecord::kDamaged,
          std::string(file) + (fs::exists(final_dir / file, ec) ? " is damaged" : " is missing"),
          std::nullopt};
}

bool is_set_aside(const fs::path& p) {
  return p.filename().string().find(".damaged-") != std::string::npos;
}

fs::path set_aside(const fs::path& final_dir) {
  for (int n = 1;; ++n) {
    const fs::path aside = final_dir.string() + ".damaged-" + std::to_string(n);
    std::error_code ec;
    if (fs::exists(aside, ec)) continue;
    fs::rename(final_dir, aside, ec);
    if (ec)
      throw std::runtime_error("cannot move " + final_dir.string() + " aside: " + ec.message());
    return aside;
  }
}

double json_number(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

nlohmann::json lifetime_json(const RunLifetime& l) {
  return {{"lifetime", l.lifetime},         {"censored", l.censored},
          {"live_q_tilde", l.live_q},       {"live_error", l.live_error},
          {"live_seconds", l.live_seconds}, {"airborne", l.airborne}};
}

RunLifetime lifetime_of(const nlohmann::json& j) {
  RunLifetime l;
  l.lifetime = json_number(j, "lifetime");
  l.censored = j.value("censored", false);
  l.live_q = json_number(j, "live_q_tilde");
  l.live_error = json_number(j, "live_error");
  l.live_seconds = json_number(j, "live_seconds", 0);
  l.airborne = json_number(j, "airborne");
  return l;
}

std::string temporary_suffix() {
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  return ".tmp-" + std::to_string(::getpid()) + "@" + host;
}

void remove_stale(const fs::path& final_dir) {
  std::error_code ec;
  const fs::path parent = final_dir.parent_path();
  if (!fs::is_directory(parent, ec)) return;
  const std::string prefix = final_dir.filename().string() + ".tmp-";
  // A checkpoint's temporary file (<checkpoint>.tmp-<pid>, no host: write_file_atomically's).
  const std::string checkpoint = final_dir.filename().string() + ".checkpoint.tmp-";
  const std::string mine = temporary_suffix();
  const std::string host = mine.substr(mine.find('@'));
  auto gone = [](const char* pid_text) {
    const long pid = std::strtol(pid_text, nullptr, 10);
    return !(pid > 0 && pid != ::getpid() &&
             (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM));
  };
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(checkpoint, 0) == 0) {
      if (gone(name.c_str() + checkpoint.size())) fs::remove(e.path(), ec);
      continue;
    }
    if (name.rfind(prefix, 0) != 0) continue;
    const auto at = name.find('@', prefix.size());
    if (at == std::string::npos || name.substr(at) != host) continue;
    if (gone(name.c_str() + prefix.size())) fs::remove_all(e.path(), ec);
  }
}

}  // namespace saltation::sweep
