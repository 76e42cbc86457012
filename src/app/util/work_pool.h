// One pool of worker threads for the commands that run many independent jobs (the runs of a
// sweep, the points of the accuracy study): each job once, handed out in the order of its index
// to whichever thread is free.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>

namespace saltation {

/// What the pool does while its jobs run: tick() every `every`, on a thread of its own, until the
/// last job is done (jobs done within one period see no tick). Without a tick, no such thread.
struct Ticker {
  std::chrono::milliseconds every{1000};
  std::function<void()> tick;
};

/// Runs job(k, worker) once for every k in 0 .. count-1 on min(workers, count) threads (at least
/// one), which `worker` numbers 0, 1, ...; the jobs are taken in the order of k, so one worker
/// runs them in that order. Returns when every job is done. A job (or a tick) that throws stops the
/// pool from starting new jobs: the jobs under way finish, the threads end, and the first exception
/// is rethrown here (jobs that report their own failures catch them themselves).
void run_jobs(std::size_t count, int workers,
              const std::function<void(std::size_t job, int worker)>& job,
              const Ticker& ticker = {});

}  // namespace saltation
