#include "io/child_call.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "common/format.hpp"

namespace pfw::io {
namespace {

// Status of a child whose work threw, or whose answer could not be written.
constexpr int kWorkThrew = 3;
constexpr int kAnswerUnwritten = 4;

// The answer travels as an 8-byte length, then its bytes: a child that dies
// halfway through writing is told from one that answered.
bool write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= std::size_t(w);
  }
  return true;
}

// The child's address space limit: what it inherited plus the budget.
void limit_child_memory(std::uint64_t budget_bytes) {
  if constexpr (!kChildMemoryBudgetApplied) return;
  std::uint64_t pages = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    unsigned long long vm = 0;
    if (std::fscanf(f, "%llu", &vm) == 1) pages = vm;
    std::fclose(f);
  }
  const std::uint64_t inherited = pages * std::uint64_t(::sysconf(_SC_PAGESIZE));
  const rlimit lim{rlim_t(inherited + budget_bytes), rlim_t(inherited + budget_bytes)};
  ::setrlimit(RLIMIT_AS, &lim);
}

[[noreturn]] void child_main(int fd, const std::function<std::string()>& work, const ChildLimits& limits) {
  // A damaged file that crashes the parser leaves no core file behind.
  const rlimit no_core{0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
  limit_child_memory(limits.memory_budget_bytes);
  std::string answer;
  try {
    answer = work();
  } catch (...) {
    ::_exit(kWorkThrew);
  }
  const std::uint64_t n = answer.size();
  const bool ok = write_all(fd, reinterpret_cast<const char*>(&n), sizeof n) && write_all(fd, answer.data(), n);
  // _exit: no atexit handlers, no stdio flush of the parent's buffers.
  ::_exit(ok ? 0 : kAnswerUnwritten);
}

}  // namespace

std::string ChildOutcome::describe(const ChildLimits& limits) const {
  switch (kind) {
    case Kind::answered: return "answered";
    case Kind::died: {
      const char* abbrev = ::sigabbrev_np(signal);
      return "was killed by signal " + std::to_string(signal) + (abbrev ? std::string(" (SIG") + abbrev + ")" : "");
    }
    case Kind::exited: return "ended with status " + std::to_string(exit_status) + " without an answer";
    case Kind::timed_out: return "did not finish in " + format_number(limits.timeout_s) + " s";
  }
  return "?";
}

ChildOutcome run_in_child(const std::function<std::string()>& work, const ChildLimits& limits) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("cannot create a pipe for a child process: ") + std::strerror(errno));
  std::fflush(nullptr);  // the child must not inherit unwritten output
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(std::string("cannot start a child process: ") + std::strerror(e));
  }
  if (pid == 0) {
    ::close(fds[0]);
    child_main(fds[1], work, limits);
  }
  ::close(fds[1]);

  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration_cast<clock::duration>(
                                           std::chrono::duration<double>(limits.timeout_s));
  std::string bytes;
  bool timed_out = false;
  char buf[1 << 16];
  for (;;) {
    const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now()).count();
    if (left_ms <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, int(std::min<long long>(left_ms, 1'000'000)));
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) continue;  // the deadline is checked at the top
    const ssize_t got = ::read(fds[0], buf, sizeof buf);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;  // end of file: the child has ended (or closed its end)
    bytes.append(buf, std::size_t(got));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }

  ChildOutcome out;
  if (timed_out) {
    out.kind = ChildOutcome::Kind::timed_out;
  } else if (WIFSIGNALED(status)) {
    out.kind = ChildOutcome::Kind::died;
    out.signal = WTERMSIG(status);
  } else {
    std::uint64_t n = 0;
    const bool whole = bytes.size() >= sizeof n &&
                       (std::memcpy(&n, bytes.data(), sizeof n), bytes.size() - sizeof n == n);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && whole) {
      out.kind = ChildOutcome::Kind::answered;
      bytes.erase(0, sizeof n);  // in place: an answer can be gigabytes
      out.answer = std::move(bytes);
    } else {
      out.kind = ChildOutcome::Kind::exited;
      out.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
  }
  return out;
}

}  // namespace pfw::io
