#include "emotune/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace emotune {
namespace {

TEST(Parallel, RunsEveryItemOnceOnAnyThreadCount) {
  for (const int jobs : {1, 2, 4, 0}) {
    std::vector<int> hits(1000, 0);
    parallel_for(hits.size(), jobs, [&](std::size_t i) { ++hits[i]; });  // distinct slots, no race
    for (int h : hits) ASSERT_EQ(h, 1) << "jobs = " << jobs;
  }
  parallel_for(0, 2, [](std::size_t) { FAIL() << "no items, no calls"; });
}

TEST(Parallel, ReportsProgressUpToTheTotal) {
  std::vector<std::size_t> seen;
  parallel_for(
      50, 3, [](std::size_t) {}, [&](std::size_t done, std::size_t total) {
        EXPECT_EQ(total, 50u);
        seen.push_back(done);
      });
  ASSERT_EQ(seen.size(), 50u);
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], i + 1);
}

TEST(Parallel, RethrowsTheFirstExceptionAfterAllWorkersStop) {
  std::atomic<int> started{0};
  // Each item takes a millisecond: were the throwing worker descheduled before its failure
  // is recorded, the other could not run out the 1000 items meanwhile (it took trivial
  // items faster than that on a loaded machine).
  EXPECT_THROW(parallel_for(1000, 2,
                            [&](std::size_t i) {
                              ++started;
                              if (i == 10) throw std::runtime_error("item 10");
                              std::this_thread::sleep_for(std::chrono::milliseconds(1));
                            }),
               std::runtime_error);
  EXPECT_LT(started.load(), 1000) << "no new items after the failure";
}

TEST(Parallel, CancelStopsNewItems) {
  std::atomic<bool> cancel{false};
  std::atomic<int> ran{0};
  parallel_for(
      1000, 2,
      [&](std::size_t i) {
        ++ran;
        if (i == 5) cancel = true;
      },
      {}, &cancel);
  EXPECT_LT(ran.load(), 1000);
  EXPECT_GE(ran.load(), 6);
}

TEST(Parallel, ResolveJobs) {
  EXPECT_EQ(resolve_jobs(3), 3);
  EXPECT_GE(resolve_jobs(0), 1);
  EXPECT_GE(resolve_jobs(-1), 1);
}

}  // namespace
}  // namespace emotune
