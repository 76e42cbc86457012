// The worker pool of the sweep and the study: every job once, in order on one worker, workers
// numbered from 0, an exception that stops the pool and reaches the caller, and a ticker that
// ticks while the jobs run and not after.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "app/util/work_pool.h"

using saltation::run_jobs;
using saltation::Ticker;
using namespace std::chrono_literals;

TEST(WorkPool, EveryJobRunsExactlyOnce) {
  for (const int workers : {1, 2, 3, 8}) {
    std::vector<std::atomic<int>> runs(1000);
    run_jobs(runs.size(), workers, [&](std::size_t k, int) { ++runs[k]; });
    for (std::size_t k = 0; k < runs.size(); ++k)
      ASSERT_EQ(runs[k], 1) << "job " << k << ", " << workers << " workers";
  }
}

TEST(WorkPool, OneWorkerRunsTheJobsInOrder) {
  std::vector<std::size_t> order;
  std::set<int> workers;
  run_jobs(50, 1, [&](std::size_t k, int worker) {
    order.push_back(k);
    workers.insert(worker);
  });
  ASSERT_EQ(order.size(), 50u);
  for (std::size_t k = 0; k < order.size(); ++k) EXPECT_EQ(order[k], k);
  EXPECT_EQ(workers, std::set<int>{0});
}

TEST(WorkPool, EachWorkerTakesItsJobsInOrderAndWorkersCountFromZero) {
  std::mutex m;
  std::vector<std::vector<std::size_t>> taken(4);
  run_jobs(400, 4, [&](std::size_t k, int worker) {
    ASSERT_GE(worker, 0);
    ASSERT_LT(worker, 4);
    std::lock_guard lock(m);
    taken[static_cast<std::size_t>(worker)].push_back(k);
  });
  std::size_t total = 0;
  for (const auto& jobs : taken) {
    total += jobs.size();
    for (std::size_t i = 1; i < jobs.size(); ++i) EXPECT_LT(jobs[i - 1], jobs[i]);
  }
  EXPECT_EQ(total, 400u);
}

TEST(WorkPool, NoMoreWorkersThanJobsAndNoneForNoJobs) {
  std::mutex m;
  std::set<int> workers;
  run_jobs(2, 16, [&](std::size_t, int worker) {
    std::lock_guard lock(m);
    workers.insert(worker);
  });
  for (const int w : workers) EXPECT_LT(w, 2);
  bool ran = false;
  run_jobs(0, 4, [&](std::size_t, int) { ran = true; });
  EXPECT_FALSE(ran);
  // Zero or fewer workers still run the jobs, on one.
  int runs = 0;
  run_jobs(3, 0, [&](std::size_t, int worker) {
    EXPECT_EQ(worker, 0);
    ++runs;
  });
  EXPECT_EQ(runs, 3);
}

TEST(WorkPool, AnExceptionStopsNewJobsLetsTheRunningOnesFinishAndReachesTheCaller) {
  // Job 0 throws once jobs 1 and 2 are under way; they finish; few if any jobs start after.
  std::atomic<int> started{0}, finished{0};
  std::atomic<bool> thrown{false};
  std::vector<std::atomic<bool>> done(100);
  try {
    run_jobs(done.size(), 3, [&](std::size_t k, int) {
      ++started;
      if (k == 0) {
        while (started < 3) std::this_thread::sleep_for(1ms);
        thrown = true;
        throw std::runtime_error("job 0 failed");
      }
      if (k <= 2)
        while (!thrown) std::this_thread::sleep_for(1ms);
      std::this_thread::sleep_for(10ms);
      done[k] = true;
      ++finished;
    });
    FAIL() << "the exception did not reach the caller";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "job 0 failed");
  }
  EXPECT_TRUE(done[1]);  // under way when job 0 threw: finished before run_jobs returned
  EXPECT_TRUE(done[2]);
  EXPECT_LT(finished, 50) << "the pool went on starting jobs after the exception";
  // One worker: nothing after the job that threw.
  std::vector<std::size_t> ran;
  EXPECT_THROW(run_jobs(10, 1,
                        [&](std::size_t k, int) {
                          ran.push_back(k);
                          if (k == 3) throw std::logic_error("job 3");
                        }),
               std::logic_error);
  EXPECT_EQ(ran, (std::vector<std::size_t>{0, 1, 2, 3}));
}

TEST(WorkPool, TheTickerTicksWhileTheJobsRunAndNotAfter) {
  std::atomic<int> ticks{0};
  run_jobs(
      4, 2, [](std::size_t, int) { std::this_thread::sleep_for(100ms); },
      Ticker{10ms, [&] { ++ticks; }});
  const int at_end = ticks;
  EXPECT_GE(at_end, 1);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(ticks, at_end);
  // Quick jobs and a slow ticker: the pool does not wait for the tick.
  const auto start = std::chrono::steady_clock::now();
  ticks = 0;
  run_jobs(
      3, 2, [](std::size_t, int) {}, Ticker{std::chrono::hours(1), [&] { ++ticks; }});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  EXPECT_EQ(ticks, 0);
  // A tick that throws is the pool's exception too.
  EXPECT_THROW(run_jobs(
                   2, 1, [](std::size_t, int) { std::this_thread::sleep_for(100ms); },
                   Ticker{10ms, [] { throw std::runtime_error("tick"); }}),
               std::runtime_error);
}
