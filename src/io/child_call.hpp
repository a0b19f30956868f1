#pragma once
// A piece of work run in a forked child process, its answer brought back
// through a pipe: for parsers whose library can crash, hang or exhaust memory
// on a damaged file (Debian's libhdf5 on a damaged HDF5 record, found by
// fuzzing: docs/reliability.md). What the child does cannot take the caller
// down: a crash, a hang past the time limit or an allocation past the memory
// budget comes back as an outcome that the caller reports.
//
// fork() without exec(): the child runs the same code on a copy of the
// caller's memory, so the work is an ordinary function. That is safe on
// glibc while other threads exist (OpenMP's pool after a parallel region):
// its fork() takes and resets the malloc and stdio locks, and the work runs
// on the one thread the child has.
#include <cstdint>
#include <functional>
#include <string>

namespace pfw::io {

// Whether this build applies ChildLimits::memory_budget_bytes: not with
// AddressSanitizer or ThreadSanitizer, whose shadow memory reserves
// terabytes of address space (their allocators' own limits apply there).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kChildMemoryBudgetApplied = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kChildMemoryBudgetApplied = false;
#else
inline constexpr bool kChildMemoryBudgetApplied = true;
#endif
#else
inline constexpr bool kChildMemoryBudgetApplied = true;
#endif

struct ChildLimits {
  double timeout_s = 60.0;  // wall clock, from the fork to the answer
  // Address space the child may map beyond what it inherits (where
  // kChildMemoryBudgetApplied).
  std::uint64_t memory_budget_bytes = std::uint64_t(4) << 30;
};

struct ChildOutcome {
  enum class Kind {
    answered,   // the work returned; `answer` holds its bytes
    died,       // killed by a signal (`signal`) before answering
    exited,     // ended (status `exit_status`) without a whole answer
    timed_out,  // still running at timeout_s, then killed
  };
  Kind kind = Kind::answered;
  std::string answer;
  int signal = 0;
  int exit_status = 0;
  // "was killed by signal 11 (SIGSEGV)", "did not finish in 60 s", ...
  std::string describe(const ChildLimits& limits) const;
};

// Runs work() in a child process under `limits`. An exception that escapes
// work() ends the child without an answer (Kind::exited, status 3): the
// work encodes the errors it wants the caller to see in its answer.
// Throws std::runtime_error only where no child can be started.
ChildOutcome run_in_child(const std::function<std::string()>& work, const ChildLimits& limits);

}  // namespace pfw::io
