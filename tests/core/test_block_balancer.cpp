// BlockBalancer: the thread runs always cover every block once, and on a
// known cost profile they converge to equal times.
#include <gtest/gtest.h>

#include <numeric>
#include <vector>

#include "core/block_balancer.hpp"

namespace pfw {
namespace {

// Every block in exactly one run, the runs in thread order.
void expect_partition(const BlockBalancer& bal, std::size_t nb, int nth) {
  std::size_t next = 0;
  for (int t = 0; t < nth; ++t) {
    EXPECT_EQ(bal.first(t, nth), next) << "thread " << t;
    EXPECT_LE(bal.first(t, nth), bal.last(t, nth));
    next = bal.last(t, nth);
  }
  EXPECT_EQ(next, nb);
}

// Runs passes whose blocks cost cost[b] seconds; returns the thread times of the last.
std::vector<double> run_passes(BlockBalancer& bal, const std::vector<double>& cost, int nth, int passes) {
  std::vector<double> times(static_cast<std::size_t>(nth));
  for (int p = 0; p < passes; ++p) {
    bal.prepare(cost.size(), nth);
    for (int t = 0; t < nth; ++t) {
      times[static_cast<std::size_t>(t)] =
          std::accumulate(cost.begin() + static_cast<long>(bal.first(t, nth)), cost.begin() + static_cast<long>(bal.last(t, nth)), 0.0);
      bal.record(t, nth, times[static_cast<std::size_t>(t)]);
    }
    bal.rebalance();
    expect_partition(bal, cost.size(), nth);
  }
  return times;
}

TEST(BlockBalancer, StartsFromEqualRuns) {
  BlockBalancer bal;
  bal.prepare(79, 2);
  EXPECT_EQ(bal.first(1, 2), 39u);
  expect_partition(bal, 79, 2);
  // A team other than the prepared one (a small system run serially) gets equal runs.
  EXPECT_EQ(bal.first(0, 1), 0u);
  EXPECT_EQ(bal.last(0, 1), 79u);
  bal.prepare(10, 4);
  expect_partition(bal, 10, 4);
}

TEST(BlockBalancer, EqualisesTimesOnASkewedProfile) {
  // A dense shell and a loose core: the last third of the blocks costs 4x.
  std::vector<double> cost(80, 1.0);
  for (std::size_t b = 54; b < cost.size(); ++b) cost[b] = 4.0;
  const double total = std::accumulate(cost.begin(), cost.end(), 0.0);
  for (int nth : {2, 3, 4}) {
    BlockBalancer bal;
    const std::vector<double> equal = run_passes(bal, cost, nth, 1);
    const double equal_max = *std::max_element(equal.begin(), equal.end());
    const std::vector<double> times = run_passes(bal, cost, nth, 20 * 16);
    const double worst = *std::max_element(times.begin(), times.end());
    // Blocks are indivisible: the best split is within one block's cost
    // (4) of the mean; equal runs are far worse on this profile.
    EXPECT_LE(worst, total / nth + 4.0) << nth << " threads";
    EXPECT_GT(equal_max, total / nth + 8.0) << nth << " threads";
  }
}

TEST(BlockBalancer, ANewShapeStartsOver) {
  std::vector<double> cost(40, 1.0);
  cost[0] = 50.0;
  BlockBalancer bal;
  run_passes(bal, cost, 2, 64);
  EXPECT_LT(bal.first(1, 2), 20u);  // moved towards the costly first block
  bal.prepare(60, 2);               // the particle count changed
  EXPECT_EQ(bal.first(1, 2), 30u);
}

}  // namespace
}  // namespace pfw
