// Tier T0 (unit): the DEM force loop's thread team: every member runs each job once, sync() is a
// barrier, the team survives many jobs and is joined cleanly (no hang at destruction).
#include "sim/dem/thread_team.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace granular::dem {
namespace {

TEST(ThreadTeam, EveryMemberRunsEachJobAndSyncIsABarrier) {
  // Both waiting paths: the default (spin, then block) and blocking at once.
  for (const auto spin : {std::chrono::nanoseconds(ThreadTeam::kSpin), std::chrono::nanoseconds(0)})
    for (int size : {1, 2, 3}) {
      ThreadTeam team(size, spin);
      ASSERT_EQ(team.size(), size);
      std::vector<long> slot(static_cast<std::size_t>(size), 0);
      std::vector<long> seen(static_cast<std::size_t>(size), 0);
      for (int round = 1; round <= 2000; ++round) {
        auto job = [&](int m) {
          slot[static_cast<std::size_t>(m)] = round * 10 + m;  // phase 1: own slot only
          team.sync();
          long sum = 0;  // phase 2: every slot is written (the barrier orders the phases)
          for (int u = 0; u < size; ++u) sum += slot[static_cast<std::size_t>(u)];
          seen[static_cast<std::size_t>(m)] = sum;
        };
        team.run(job);
        const long expect = size * round * 10L + size * (size - 1) / 2;
        for (int m = 0; m < size; ++m)
          ASSERT_EQ(seen[static_cast<std::size_t>(m)], expect)
              << "size " << size << " round " << round;
      }
    }
  EXPECT_THROW(ThreadTeam(0), std::invalid_argument);
}

TEST(ThreadTeam, RunReturnsOnlyWhenAllMembersFinished) {
  ThreadTeam team(2);
  std::atomic<int> done{0};
  for (int round = 0; round < 500; ++round) {
    done = 0;
    auto job = [&](int /*m*/) { done.fetch_add(1); };
    team.run(job);
    ASSERT_EQ(done.load(), 2);
  }
}

// A member that waits longer than its spin blocks in the kernel (and is woken): with no spin,
// the member that arrives first while its partner sleeps must block, and the job completes.
TEST(ThreadTeam, AWaitLongerThanTheSpinBlocksAndIsWoken) {
  ThreadTeam team(2, std::chrono::nanoseconds(0));
  std::atomic<int> after{0};
  auto job = [&](int m) {
    if (m == 1) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    team.sync();
    after.fetch_add(1);
  };
  team.run(job);
  EXPECT_EQ(after.load(), 2);
  EXPECT_GE(team.blocked_waits(), 1u);
}

}  // namespace
}  // namespace granular::dem
