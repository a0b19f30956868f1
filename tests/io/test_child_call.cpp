// run_in_child (src/io/child_call.hpp): each way a child can end, provoked on
// purpose, comes back as its outcome; and read_record_guarded gives what the
// in-process reader gives, record and errors alike.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "common/input_error.hpp"
#include "io/child_call.hpp"
#include "io/record_h5.hpp"

using namespace pfw;
using Kind = io::ChildOutcome::Kind;

TEST(ChildCall, AnswerComesBackWhole) {
  // 5 MB: many times the pipe's 64 KiB buffer, so the reading loop is run.
  std::string big(5'000'000, 'x');
  for (std::size_t i = 0; i < big.size(); i += 4099) big[i] = char('a' + i % 26);
  const auto out = io::run_in_child([&] { return big; }, {});
  ASSERT_EQ(out.kind, Kind::answered) << out.describe({});
  EXPECT_EQ(out.answer, big);
  // An empty answer is an answer, not a child that said nothing.
  const auto empty = io::run_in_child([] { return std::string(); }, {});
  EXPECT_EQ(empty.kind, Kind::answered);
  EXPECT_TRUE(empty.answer.empty());
}

TEST(ChildCall, ACrashIsAnOutcome) {
  const auto out = io::run_in_child(
      []() -> std::string {
        std::signal(SIGSEGV, SIG_DFL);  // past a sanitizer's handler: the default action
        ::raise(SIGSEGV);
        return "not reached";
      },
      {});
  ASSERT_EQ(out.kind, Kind::died);
  EXPECT_EQ(out.signal, SIGSEGV);
  EXPECT_EQ(out.describe({}), "was killed by signal 11 (SIGSEGV)");
}

TEST(ChildCall, AnExceptionEndsTheChildWithoutAnswer) {
  const auto out = io::run_in_child([]() -> std::string { throw std::runtime_error("inside"); }, {});
  ASSERT_EQ(out.kind, Kind::exited);
  EXPECT_EQ(out.exit_status, 3);
}

TEST(ChildCall, AHangIsKilledAtTheTimeLimit) {
  io::ChildLimits lim;
  lim.timeout_s = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const auto out = io::run_in_child(
      []() -> std::string {
        for (;;) ::pause();
      },
      lim);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(out.kind, Kind::timed_out);
  EXPECT_EQ(out.describe(lim), "did not finish in 0.3 s");
  // At least the limit; the upper bound only says the kill is not lost
  // (a noisy machine may add seconds, never a minute).
  EXPECT_GE(took_s, 0.3);
  EXPECT_LT(took_s, 60.0);
}

TEST(ChildCall, TheMemoryBudgetBindsTheChild) {
  if (!io::kChildMemoryBudgetApplied) GTEST_SKIP() << "the address-space budget is not applied under a sanitizer (child_call.hpp)";
  io::ChildLimits lim;
  lim.memory_budget_bytes = std::uint64_t(64) << 20;
  // 256 MiB is past the budget: the allocation fails in the child, and the
  // child reports it; 16 MiB is within it.
  const auto probe = [](std::size_t bytes) {
    return [bytes]() -> std::string {
      try {
        std::vector<char> v(bytes, 1);
        return "allocated " + std::to_string(v.size());
      } catch (const std::bad_alloc&) {
        return "refused";
      }
    };
  };
  const auto over = io::run_in_child(probe(std::size_t(256) << 20), lim);
  ASSERT_EQ(over.kind, Kind::answered);
  EXPECT_EQ(over.answer, "refused");
  const auto within = io::run_in_child(probe(std::size_t(16) << 20), lim);
  ASSERT_EQ(within.kind, Kind::answered);
  EXPECT_EQ(within.answer, "allocated " + std::to_string(std::size_t(16) << 20));
  // The caller itself is not bound by its child's budget.
  std::vector<char> here(std::size_t(256) << 20, 1);
  EXPECT_EQ(here.back(), 1);
}

TEST(ChildCall, WorksWhileOtherThreadsRun) {
  // A thread that allocates and prints all the while: fork() must not hand
  // the child a malloc or stdio lock that no thread of its own will release.
  std::atomic<bool> stop{false};
  std::thread busy([&] {
    while (!stop) {
      std::vector<double> v(1000, 1.0);
      std::fprintf(stderr, "%s", v.empty() ? "x" : "");
    }
  });
  for (int i = 0; i < 50; ++i) {
    const auto out = io::run_in_child([] { return std::string(std::vector<char>(100'000, 'y').data(), 10); }, {});
    ASSERT_EQ(out.kind, Kind::answered) << out.describe({});
    EXPECT_EQ(out.answer, "yyyyyyyyyy");
  }
  stop = true;
  busy.join();
}

namespace {

ident::Record small_record() {
  ident::Record r;
  for (int i = 0; i < 200; ++i) {
    r.time_s.push_back(0.002 * i);
    r.accel_mps2.push_back(i < 100 ? -9.81 : 3.0 * std::exp(-0.02 * (i - 100)) * std::cos(0.3 * (i - 100)));
  }
  r.wheel_angle_rad = std::vector<double>(200, 1.25);
  r.metadata = {{"rpm", "87"}, {"mass_kg", "3.18"}, {"note", "caf\xc3\xa9"}};
  return r;
}

}  // namespace

TEST(ChildCall, GuardedRecordEqualsTheInProcessOne) {
  const auto path = (std::filesystem::temp_directory_path() / ("pfw_guarded_" + std::to_string(::getpid()) + ".h5"));
  std::filesystem::remove(path);
  io::write_record_h5(path.string(), "/drops/d1", small_record());
  const std::string spec = path.string() + ":/drops/d1";
  const auto here = io::read_record_any(spec);
  const auto there = io::read_record_guarded(spec);
  EXPECT_EQ(there.time_s, here.time_s);
  EXPECT_EQ(there.accel_mps2, here.accel_mps2);
  ASSERT_TRUE(there.wheel_angle_rad.has_value());
  EXPECT_EQ(*there.wheel_angle_rad, *here.wheel_angle_rad);
  EXPECT_EQ(there.metadata, here.metadata);
  EXPECT_EQ(there.source_file, here.source_file);
  EXPECT_EQ(there.source_line, here.source_line);

  // The in-process reader's InputError, part for part.
  const auto parts = [](const std::string& s, bool guarded) {
    try {
      (void)(guarded ? io::read_record_guarded(s) : io::read_record_any(s));
    } catch (const InputError& e) {
      return std::vector<std::string>{e.file(), e.where(), e.value(), e.rule()};
    }
    return std::vector<std::string>{};
  };
  const std::string missing = path.string() + ":/drops/none";
  ASSERT_FALSE(parts(missing, false).empty());
  EXPECT_EQ(parts(missing, true), parts(missing, false));
  std::filesystem::remove(path);
}
