#pragma once
// Which thread computes which blocks of a parallel pass. The passes work on
// fixed blocks of particles and sum per block, so the results do not depend
// on who computes a block; only the time does. The work per particle varies
// across a drum or a wheel (a dense shell, a loose core, the walls), and
// equal block counts leave one thread waiting for the other
// (docs/benchmarks.md). Each thread keeps one contiguous run of blocks, so
// it keeps the same particles in its cache from step to step, and the runs
// are resized after every few passes so that each would have taken the same
// time: the blocks' cost is taken as uniform within each thread's run at its
// measured time.
#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace pfw {

// Blocks of `size` particles that n particles fill.
inline std::size_t block_count(std::size_t n, std::size_t size) { return (n + size - 1) / size; }

class BlockBalancer {
public:
  // Calls per_block(b) for each of nb blocks, on the team's threads when
  // `parallel`, each thread on its run, and resizes the runs by their times.
  template <class PerBlock>
  void run(std::size_t nb, bool parallel, PerBlock&& per_block) {
    prepare(nb, omp_get_max_threads());
#pragma omp parallel if (parallel)
    {
      const int t = omp_get_thread_num(), nth = omp_get_num_threads();
      const double start_s = omp_get_wtime();
      for (std::size_t b = first(t, nth); b < last(t, nth); ++b) per_block(b);
      record(t, nth, omp_get_wtime() - start_s);
    }
    rebalance();
  }

  // The steps of run(), public for the tests.
  // Before the parallel region: the pass has nb blocks and up to nth threads.
  // A new shape starts from equal runs.
  void prepare(std::size_t nb, int nth) {
    if (nb == nb_ && start_.size() == static_cast<std::size_t>(nth) + 1) return;
    nb_ = nb;
    start_.resize(static_cast<std::size_t>(nth) + 1);
    for (int t = 0; t <= nth; ++t) start_[static_cast<std::size_t>(t)] = equal_start(t, nth);
    seconds_.assign(static_cast<std::size_t>(nth), 0.0);
    passes_ = 0;
  }

  // Inside the region: the blocks [first, last) of thread t of a team of
  // nth (a team smaller than prepared, as for a small system run serially,
  // gets equal runs).
  std::size_t first(int t, int nth) const { return matches(nth) ? start_[static_cast<std::size_t>(t)] : equal_start(t, nth); }
  std::size_t last(int t, int nth) const { return first(t + 1, nth); }

  // Inside the region: thread t spent `seconds` on its run.
  void record(int t, int nth, double seconds) {
    if (matches(nth)) seconds_[static_cast<std::size_t>(t)] += seconds;
  }

  // After the region: every kWindow passes, moves the boundaries to where
  // the window's summed times would have been equal (a single pass's times
  // scatter by +-5 % on a busy machine; the window averages them out).
  void rebalance() {
    const std::size_t nth = seconds_.size();
    if (nth < 2 || ++passes_ < kWindow) return;
    passes_ = 0;
    double total = 0;
    for (double s : seconds_) total += s;
    if (total > 0.0) {
      std::vector<std::size_t> next(start_);
      // Cumulative time at block b, linear within each run.
      std::size_t k = 0;
      double before = 0;  // time of the runs before run k
      for (std::size_t t = 1; t < nth; ++t) {
        const double target = total * static_cast<double>(t) / static_cast<double>(nth);
        while (k + 1 < nth && before + seconds_[k] < target) before += seconds_[k++];
        const double blocks_k = static_cast<double>(start_[k + 1] - start_[k]);
        const double into = seconds_[k] > 0.0 ? (target - before) / seconds_[k] : 0.5;
        next[t] = static_cast<std::size_t>(static_cast<double>(start_[k]) + std::clamp(into, 0.0, 1.0) * blocks_k + 0.5);
      }
      for (std::size_t t = 1; t < nth; ++t) next[t] = std::clamp(next[t], next[t - 1], nb_);
      start_ = next;
    }
    std::fill(seconds_.begin(), seconds_.end(), 0.0);
  }

private:
  bool matches(int nth) const { return start_.size() == static_cast<std::size_t>(nth) + 1; }
  std::size_t equal_start(int t, int nth) const {
    return nb_ * static_cast<std::size_t>(t) / static_cast<std::size_t>(nth);
  }

  static constexpr int kWindow = 16;  // passes timed per rebalance
  std::size_t nb_ = 0;
  int passes_ = 0;
  std::vector<std::size_t> start_;  // thread t computes blocks [start_[t], start_[t + 1])
  std::vector<double> seconds_;     // each thread's time, summed over the current window
};

}  // namespace pfw
