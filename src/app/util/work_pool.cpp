#include "app/util/work_pool.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace saltation {

void run_jobs(std::size_t count, int workers,
              const std::function<void(std::size_t job, int worker)>& job, const Ticker& ticker) {
  if (count == 0) return;
  const std::size_t threads = std::min(static_cast<std::size_t>(std::max(workers, 1)), count);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto keep = [&](std::exception_ptr e) {
    std::lock_guard lock(error_mutex);
    if (!error) error = std::move(e);
    failed = true;
  };
  // Each thread takes the next job until none is left or one has failed.
  auto work = [&](int worker) {
    while (!failed) {
      const std::size_t k = next++;
      if (k >= count) return;
      try {
        job(k, worker);
      } catch (...) {
        keep(std::current_exception());
      }
    }
  };

  // The ticker waits a period at a time, woken early when the workers are done.
  std::mutex wait_mutex;
  std::condition_variable wake;
  bool all_done = false;
  std::thread tick_thread;
  if (ticker.tick)
    tick_thread = std::thread([&] {
      std::unique_lock lock(wait_mutex);
      while (!wake.wait_for(lock, ticker.every, [&] { return all_done; })) {
        try {
          ticker.tick();
        } catch (...) {
          keep(std::current_exception());
          return;
        }
      }
    });
  std::vector<std::thread> pool;
  for (std::size_t w = 0; w < threads; ++w) pool.emplace_back(work, static_cast<int>(w));
  for (auto& t : pool) t.join();
  if (tick_thread.joinable()) {
    {
      std::lock_guard lock(wait_mutex);
      all_done = true;
    }
    wake.notify_all();
    tick_thread.join();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace saltation
