#include "sweep/sweep_runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <sstream>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/json_text.hpp"
#include "common/shell_quote.hpp"
#include "io/checkpoint.hpp"
#include "io/sweep_table.hpp"
#include "pfw/version.hpp"
#include "run/run_context.hpp"

namespace pfw::sweep {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

fs::path task_dir(const SweepOptions& opt, const io::SweepTask& t) { return opt.out_dir / "points" / t.name; }

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  try {
    json j;
    in >> j;
    return j;
  } catch (const json::exception&) {
    return nullptr;  // half-written or damaged: as if absent
  }
}

// A drop test or scene run writes summary.json; an ensemble, ensemble.json.
json read_result(const fs::path& dir) {
  json r = read_json(dir / "summary.json");
  return r.is_object() ? r : read_json(dir / "ensemble.json");
}

// done: completed by this build. other_build: completed by another build
// (aggregated as completed, with its code_version; run again by a sweep).
enum class Kind { done, other_build, failed, resumable, fresh };

struct TaskStatus {
  Kind kind = Kind::fresh;
  json task;    // OUT/points/<task>/task.json: what the sweep recorded
  json result;  // the run's summary
};

TaskStatus status_of(const io::SweepSpec& spec, const SweepOptions& opt, const io::SweepTask& t) {
  const fs::path dir = task_dir(opt, t);
  TaskStatus s;
  s.task = read_json(dir / "task.json");
  s.result = read_result(dir);
  const bool same = s.task.is_object() && s.task.value("overrides", json()) == json(t.overrides) &&
                    s.task.value("base_config", "") == spec.base_config.string();
  if (!same) return s;
  const int rc = s.task.value("exit_code", -1);
  if (rc == 0 && s.result.is_object() && s.result.value("status", "") == "completed")
    s.kind = s.result.value("code_version", "") == kVersion ? Kind::done : Kind::other_build;
  else if (rc > 0 && rc != kExitInterrupted)
    s.kind = Kind::failed;  // run again from the start: its checkpoint would fail the same way
  else if (fs::exists(dir / io::kCheckpointFileName))
    s.kind = Kind::resumable;
  return s;
}

// The last non-empty line of a run's stderr: its error message.
std::string last_error_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

// Holds an exclusive lock on a file for the object's life (flock: released
// by the kernel when the process dies, so a killed sweep leaves none).
class FileLock {
public:
  explicit FileLock(const fs::path& file) {
    fd_ = ::open(file.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd_ < 0 || ::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      if (fd_ >= 0) ::close(fd_);
      throw InputError(file.parent_path().string(), "", "",
                       "another pfwheel sweep is running in this folder (it holds " + file.filename().string() + ")");
    }
  }
  ~FileLock() { ::close(fd_); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

private:
  int fd_ = -1;
};

int threads_of(const io::SweepSpec& spec, const SweepOptions& opt) {
  return opt.threads > 0 ? opt.threads : spec.threads_per_point;
}

// A started run: its process, and whether it goes on from a checkpoint.
struct Launched {
  pid_t pid = 0;  // 0: nothing started, the task turned out done
  bool resumed = false;
};

// Starts `pfwheel run` for one task; stdout to log.txt, stderr to
// stderr.txt in its folder. The task's lock (flock on .task.lock) is taken
// first and handed to the run, which holds it until it exits: a run left
// behind by a killed sweep (stopping after its SIGTERM) is waited for, never
// run beside. The task's state is read under the lock. The child dies with
// the sweep (SIGTERM, so it checkpoints), and a resumed run appends to its logs.
Launched launch(const io::SweepSpec& spec, const SweepOptions& opt, const io::SweepTask& t) {
  const fs::path dir = task_dir(opt, t);
  fs::create_directories(dir);
  const int lock_fd = ::open((dir / ".task.lock").c_str(), O_CREAT | O_RDWR, 0644);  // inherited by the run
  if (lock_fd < 0) throw std::runtime_error("cannot open " + (dir / ".task.lock").string());
  if (::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    if (!opt.quiet) std::printf("  %s: waiting for an earlier run of it to stop\n", t.name.c_str());
    std::fflush(stdout);
    ::flock(lock_fd, LOCK_EX);
  }
  const Kind kind = status_of(spec, opt, t).kind;
  if (kind == Kind::done) {
    ::close(lock_fd);
    return {};
  }
  const int threads = threads_of(spec, opt);
  if (kind != Kind::resumable) fs::remove(dir / io::kCheckpointFileName);  // a stale one would be resumed later
  write_text_atomic(dir / "task.json", json_text(json{{"status", "running"},
                                                      {"overrides", t.overrides},
                                                      {"base_config", spec.base_config.string()},
                                                      {"threads", threads},
                                                      {"resumed", kind == Kind::resumable}}) +
                                           "\n");
  std::vector<std::string> args{opt.pfwheel.string(), "run"};
  if (kind == Kind::resumable) {
    args.insert(args.end(), {"--resume", dir.string()});
  } else {
    args.push_back(spec.base_config.string());
    for (const std::string& o : t.overrides) args.insert(args.end(), {"--set", o});
    args.insert(args.end(), {"--out", dir.string()});
  }
  // Not --quiet: the run's progress, a line a minute, goes to its log.txt.
  args.insert(args.end(), {"--threads", std::to_string(threads)});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out_log = (dir / "log.txt").string(), err_log = (dir / "stderr.txt").string();
  const int flags = O_WRONLY | O_CREAT | (kind == Kind::resumable ? O_APPEND : O_TRUNC);
  const pid_t parent = ::getpid();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot start a run: fork failed");
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(128 + SIGTERM);  // the sweep died before prctl
    const int o = ::open(out_log.c_str(), flags, 0644), e = ::open(err_log.c_str(), flags, 0644);
    if (o < 0 || e < 0) ::_exit(kExitFailure);
    ::dup2(o, STDOUT_FILENO);
    ::dup2(e, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    std::perror("pfwheel sweep: cannot exec pfwheel");
    ::_exit(127);
  }
  ::close(lock_fd);  // the run's copy holds the lock now
  return {pid, kind == Kind::resumable};
}

int exit_code_of(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return kExitFailure;
}

// Records a finished run in its task.json.
void record_finish(const io::SweepSpec& spec, const SweepOptions& opt, const io::SweepTask& t, int rc, double wall_s,
                   bool resumed) {
  const fs::path dir = task_dir(opt, t);
  std::string status = rc == 0 ? "completed" : rc == kExitInterrupted || rc == 128 + SIGTERM ? "interrupted" : "failed";
  json j{{"status", status},
         {"exit_code", rc == 128 + SIGTERM ? kExitInterrupted : rc},
         {"overrides", t.overrides},
         {"base_config", spec.base_config.string()},
         {"threads", threads_of(spec, opt)},
         {"resumed", resumed},
         {"wall_seconds", wall_s}};
  if (rc != 0) j["error"] = last_error_line(dir / "stderr.txt");
  write_text_atomic(dir / "task.json", json_text(j) + "\n");
}

std::string duration_text(double s) {
  char b[64];
  if (s < 90) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 5400) std::snprintf(b, sizeof b, "%.0f min %02.0f s", std::floor(s / 60), std::fmod(s, 60));
  else std::snprintf(b, sizeof b, "%.0f h %02.0f min", std::floor(s / 3600), std::fmod(s, 3600) / 60);
  return b;
}

void write_manifest(const io::SweepSpec& spec, const SweepOptions& opt, const std::string& executor) {
  json tasks = json::array();
  for (const io::SweepTask& t : spec.tasks) tasks.push_back({{"name", t.name}, {"overrides", t.overrides}});
  write_text_atomic(opt.out_dir / "sweep_manifest.json",
                    json_text(json{{"sweep_file", fs::absolute(spec.file).lexically_normal().string()},
                                   {"base_config", spec.base_config.string()},
                                   {"code_version", kVersion},
                                   {"executor", executor},
                                   {"command_line", opt.command_line},
                                   {"tasks", tasks}}) +
                        "\n");
}

// ---- the aggregate --------------------------------------------------------

const json* at_path(const json& j, const std::string& dotted) {
  const json* cur = &j;
  std::size_t start = 0;
  while (cur && cur->is_object()) {
    const std::size_t dot = dotted.find('.', start);
    const std::string key = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    auto it = cur->find(key);
    if (it == cur->end()) return nullptr;
    cur = &*it;
    if (dot == std::string::npos) return cur;
    start = dot + 1;
  }
  return nullptr;
}

double number_at(const json& j, const std::string& path) {
  const json* v = at_path(j, path);
  if (!v) return kNaN;
  if (v->is_number()) return v->get<double>();
  if (v->is_boolean()) return v->get<bool>() ? 1.0 : 0.0;
  return kNaN;
}

// A result column: its name, units, description and where the value is in a
// drop or scene run's summary.json and in an ensemble's ensemble.json.
struct ResultColumn {
  const char* name;
  const char* units;
  const char* doc;
  const char* summary_path;
  const char* ensemble_path;
};

constexpr ResultColumn kResultColumns[] = {
    {"simulated_s", "s", "simulated time", "simulated_seconds", ""},
    {"particle_steps_per_s", "1/s", "particles x steps per wall second", "particle_steps_per_s", ""},
    {"peak_rss_mb", "MB", "peak resident memory of the run", "peak_rss_mb", ""},
    {"zeta", "1", "identified damping ratio (the identification's chosen method; ensemble: mean)", "identified.zeta",
     "identified.zeta.mean"},
    {"fd_hz", "Hz", "identified damped frequency (ensemble: mean)", "identified.fd_hz", "identified.fd_hz.mean"},
    {"fn_hz", "Hz", "identified natural frequency (ensemble: mean)", "identified.fn_hz", "identified.fn_hz.mean"},
    {"k_N_per_m", "N/m", "identified stiffness (ensemble: mean)", "identified.k_N_per_m", "identified.k_N_per_m.mean"},
    {"c_Ns_per_m", "N s/m", "identified damping coefficient (ensemble: mean)", "identified.c_Ns_per_m",
     "identified.c_Ns_per_m.mean"},
    {"zeta_sd", "1", "ensemble: standard deviation of zeta over the drops", "", "identified.zeta.sd"},
    {"fd_hz_sd", "Hz", "ensemble: standard deviation of fd", "", "identified.fd_hz.sd"},
    {"k_N_per_m_sd", "N/m", "ensemble: standard deviation of k", "", "identified.k_N_per_m.sd"},
    {"drops", "1", "ensemble: drops identified", "", "identified.zeta.n"},
    {"pia_certified", "1",
     "1: the PIA result is inside its certified range (0 < zeta <= 0.3, above its filter's floor) and agrees with "
     "the timefit within their certified errors",
     "identified.pia.certified", ""},
    {"pia_agrees_with_timefit", "1",
     "1: the PIA and the timefit agree within their certified errors (zeta 21 %, fd 7.7 %), or the timefit gave "
     "no decay to check against",
     "identified.pia.timefit_agreement.agree", ""},
    {"pia_at_filter_floor", "1", "1: the PIA's decay rate is its own filter's floor (the result is the filter's)",
     "identified.pia.at_filter_floor", ""},
    {"timefit_zeta", "1", "damping ratio of the time-domain fit, beside the PIA", "identified.timefit.zeta", ""},
    {"timefit_fn_hz", "Hz", "natural frequency of the time-domain fit", "identified.timefit.fn_hz", ""},
    {"timefit_k_N_per_m", "N/m", "stiffness of the time-domain fit", "identified.timefit.k_N_per_m", ""},
    {"escaped", "1", "spheres that left the carcass", "escaped", ""},
    {"energy_balance_relative_error", "1", "(energy out - in) / |in| of the drop test", "energy_balance.relative_error",
     ""},
    {"release_time_s", "s", "release from the hold", "release_time_s", ""},
    {"impact_time_s", "s", "first carcass-pad contact", "impact_time_s", ""},
    {"steady_at_release", "1", "1: the hold reached its steady criterion before release", "steady_at_release", ""},
};

// "90", "-1.5e3": a number; anything else (lists, names) is text.
bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v);
}

struct Aggregate {
  int done = 0, failed = 0, unfinished = 0;
};

Aggregate aggregate(const io::SweepSpec& spec, const SweepOptions& opt) {
  const std::size_t n = spec.tasks.size();
  std::vector<TaskStatus> st;
  for (const io::SweepTask& t : spec.tasks) st.push_back(status_of(spec, opt, t));
  std::vector<io::SweepColumn> cols;
  auto text_col = [&](const char* name, const char* doc, const std::function<std::string(std::size_t)>& f) {
    io::SweepColumn c{name, "", doc, false, {}, {}};
    for (std::size_t i = 0; i < n; ++i) c.texts.push_back(f(i));
    cols.push_back(std::move(c));
  };
  auto num_col = [&](const std::string& name, const std::string& units, const std::string& doc,
                     const std::function<double(std::size_t)>& f, bool drop_if_empty) {
    io::SweepColumn c{name, units, doc, true, {}, {}};
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      c.numbers.push_back(f(i));
      any = any || std::isfinite(c.numbers.back());
    }
    if (any || !drop_if_empty) cols.push_back(std::move(c));
  };
  text_col("task", "the run's folder under points/", [&](std::size_t i) { return spec.tasks[i].name; });
  num_col("point", "1", "the point's number (1-based; grid points first)",
          [&](std::size_t i) { return spec.tasks[i].point + 1.0; }, false);
  num_col("repeat", "1", "the repeat (1-based)", [&](std::size_t i) { return spec.tasks[i].repeat + 1.0; }, false);
  num_col("seed", "1", "time.seed of the run", [&](std::size_t i) { return static_cast<double>(spec.tasks[i].seed); },
          false);
  for (std::size_t k = 0; k < spec.keys.size(); ++k) {
    const std::string& key = spec.keys[k];
    std::vector<std::string> vals(n);
    bool numeric = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (const auto b = spec.base_values.find(key); b != spec.base_values.end()) vals[i] = b->second;
      for (const auto& [kk, v] : spec.tasks[i].inputs)
        if (kk == key) vals[i] = v;
      double d;
      numeric = numeric && (vals[i].empty() || parse_number(vals[i], d));
    }
    io::SweepColumn c{key, "", "swept input: the config key " + key + " (units in the key's name); the base's value where a point does not set it", numeric, {}, {}};
    for (const std::string& v : vals) {
      double d = kNaN;
      if (numeric) {
        if (!v.empty()) parse_number(v, d);
        c.numbers.push_back(d);
      } else {
        c.texts.push_back(v);
      }
    }
    if (numeric) c.units = "as the key";
    cols.push_back(std::move(c));
  }
  Aggregate a;
  text_col("status", "completed, failed, interrupted (resumable) or not run", [&](std::size_t i) -> std::string {
    switch (st[i].kind) {
      case Kind::done:
      case Kind::other_build: return "completed";
      case Kind::failed: return "failed";
      case Kind::resumable: return "interrupted";
      case Kind::fresh: return st[i].task.is_object() ? "unfinished" : "not run";
    }
    return "?";
  });
  text_col("code_version", "the build that made the run (a sweep reruns what another build made)",
           [&](std::size_t i) -> std::string {
             return st[i].result.is_object() ? st[i].result.value("code_version", "") : "";
           });
  for (const TaskStatus& s : st) {
    if (s.kind == Kind::done || s.kind == Kind::other_build) ++a.done;
    else if (s.kind == Kind::failed) ++a.failed;
    else ++a.unfinished;
  }
  num_col("exit_code", "1", "the run's exit status (docs/reliability.md)", [&](std::size_t i) {
    return st[i].task.is_object() && st[i].task.contains("exit_code") ? st[i].task["exit_code"].get<double>() : kNaN;
  }, false);
  num_col("wall_s", "s", "wall time of the run's last attempt", [&](std::size_t i) {
    return st[i].task.is_object() ? st[i].task.value("wall_seconds", kNaN) : kNaN;
  }, false);
  num_col("threads", "1", "OpenMP threads of the run", [&](std::size_t i) {
    return st[i].task.is_object() ? st[i].task.value("threads", kNaN) : kNaN;
  }, false);
  text_col("error", "the failed run's error message (its stderr's last line)", [&](std::size_t i) -> std::string {
    const bool ok = st[i].kind == Kind::done || st[i].kind == Kind::other_build;
    return ok || !st[i].task.is_object() ? "" : st[i].task.value("error", "");
  });
  const auto result = [&](std::size_t i) -> const json& {
    static const json none;
    const bool ok = st[i].kind == Kind::done || st[i].kind == Kind::other_build;
    return ok ? st[i].result : none;  // only finished runs' numbers
  };
  for (const ResultColumn& rc : kResultColumns)
    num_col(rc.name, rc.units, rc.doc, [&](std::size_t i) {
      const json& r = result(i);
      if (!r.is_object()) return kNaN;
      const bool ensemble = r.contains("drops");
      const char* path = ensemble ? rc.ensemble_path : rc.summary_path;
      return *path ? number_at(r, path) : kNaN;
    }, true);
  // Charge measures of spin runs (summary.json `charge`), whatever they are.
  std::vector<std::string> charge_keys;
  for (std::size_t i = 0; i < n; ++i)
    if (const json* c = at_path(result(i), "charge"); c && c->is_object())
      for (const auto& [k, v] : c->items())
        if ((v.is_number() || v.is_boolean()) &&
            std::find(charge_keys.begin(), charge_keys.end(), k) == charge_keys.end())
          charge_keys.push_back(k);
  for (const std::string& k : charge_keys) {
    const auto us = k.rfind('_');
    const std::string suffix = us == std::string::npos ? "" : k.substr(us + 1);
    const std::map<std::string, std::string> by_suffix{{"mm", "mm"}, {"m", "m"}, {"s", "s"}, {"rpm", "rpm"},
                                                       {"mps", "m/s"}};
    const auto u = by_suffix.find(suffix);
    const std::string units = u != by_suffix.end() ? u->second : "1";
    num_col("charge_" + k, units, "spin run's charge measure " + k + " (docs/sweeps.md)",
            [&](std::size_t i) { return number_at(result(i), "charge." + k); }, true);
  }
  io::SweepTableInfo info;
  info.sweep_file = spec.file.string();
  info.sweep_text = spec.text;
  info.base_config = spec.base_config.string();
  {
    std::ifstream in(spec.base_config, std::ios::binary);
    std::ostringstream t;
    t << in.rdbuf();
    info.base_config_text = t.str();
  }
  info.code_version = kVersion;
  info.command_line = opt.command_line;
  io::write_sweep_table(opt.out_dir, cols, info);
  return a;
}

int final_status(const Aggregate& a, bool interrupted) {
  if (interrupted) return kExitInterrupted;
  return a.failed > 0 || a.unfinished > 0 ? kExitFailure : kExitOk;
}

void print_final(const SweepOptions& opt, const Aggregate& a, double wall_s) {
  if (opt.quiet) return;
  std::printf("sweep: %d completed, %d failed, %d unfinished in %s; wrote %s/sweep.csv and sweep.h5\n", a.done,
              a.failed, a.unfinished, duration_text(wall_s).c_str(), opt.out_dir.string().c_str());
  std::fflush(stdout);
}

// Waits for one child, forwarding a stop request (SIGINT/SIGTERM) once.
// Returns {pid, wait status}; pid 0 while none has ended.
std::pair<pid_t, int> poll_child(const std::map<pid_t, std::size_t>& running, bool& forwarded) {
  int status = 0;
  const pid_t pid = ::waitpid(-1, &status, WNOHANG);
  if (pid > 0) return {pid, status};
  if (run::g_stop_requested.load() && !forwarded) {
    for (const auto& [p, i] : running) ::kill(p, SIGTERM);  // each run checkpoints and stops
    forwarded = true;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return {0, 0};
}

}  // namespace

int run_local(const io::SweepSpec& spec, const SweepOptions& opt) {
  fs::create_directories(opt.out_dir);
  FileLock lock(opt.out_dir / ".sweep.lock");
  run::install_stop_handlers();
  write_manifest(spec, opt, "local");
  const double t0 = run::wall_clock_s();
  std::vector<std::size_t> queue;
  std::vector<bool> resumed(spec.tasks.size(), false);
  int done_before = 0, resumable = 0, failed_before = 0;
  for (std::size_t i = 0; i < spec.tasks.size(); ++i) {
    const Kind k = status_of(spec, opt, spec.tasks[i]).kind;
    if (k == Kind::done) {
      ++done_before;
      continue;
    }
    resumable += k == Kind::resumable;
    failed_before += k == Kind::failed;
    queue.push_back(i);
  }
  const std::size_t total = spec.tasks.size();
  if (!opt.quiet) {
    std::printf("pfwheel %s: sweep %s: %zu runs of %s (%zu points x %d repeat(s)); %d done before, %d to resume, %d "
                "failed before and run again; %d at a time, %d thread(s) each; output in %s\n",
                kVersion, spec.file.string().c_str(), total, spec.base_config.filename().string().c_str(),
                total / static_cast<std::size_t>(spec.repeats), spec.repeats, done_before, resumable, failed_before,
                opt.jobs, threads_of(spec, opt), opt.out_dir.string().c_str());
    std::fflush(stdout);
  }
  std::map<pid_t, std::size_t> running;
  std::map<std::size_t, double> started;
  std::size_t next = 0;
  int done = done_before, failed = 0;
  double wall_done_s = 0.0;
  int finished_here = 0;
  bool forwarded = false;
  while (next < queue.size() || !running.empty()) {
    while (!run::g_stop_requested.load() && next < queue.size() && static_cast<int>(running.size()) < opt.jobs) {
      const std::size_t i = queue[next++];
      const Launched l = launch(spec, opt, spec.tasks[i]);
      if (l.pid == 0) {  // finished by a run that a killed sweep left behind
        ++done;
        continue;
      }
      running[l.pid] = i;
      resumed[i] = l.resumed;
      started[i] = run::wall_clock_s();
    }
    if (run::g_stop_requested.load() && running.empty()) break;
    const auto [pid, status] = poll_child(running, forwarded);
    if (pid == 0) continue;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t i = it->second;
    running.erase(it);
    const double wall_s = run::wall_clock_s() - started[i];
    const int rc = exit_code_of(status);
    record_finish(spec, opt, spec.tasks[i], rc, wall_s, resumed[i]);
    const bool stopped = rc == kExitInterrupted || rc == 128 + SIGTERM;
    if (rc == 0) {
      ++done;
      wall_done_s += wall_s;
      ++finished_here;
    } else if (!stopped) {
      ++failed;
    }
    aggregate(spec, opt);  // the table so far, for a look while the sweep runs
    if (!opt.quiet) {
      const std::size_t waiting = queue.size() - next;
      std::string eta;
      if (finished_here > 0 && (waiting + running.size()) > 0)
        eta = "; ETA " + duration_text(wall_done_s / finished_here *
                                       std::ceil(static_cast<double>(waiting + running.size()) / opt.jobs));
      const std::string what = rc == 0 ? "completed" : stopped ? "stopped (checkpointed)" : "FAILED (exit " +
                                                                                        std::to_string(rc) + ")";
      std::printf("  %s %s in %s: %d/%zu done, %zu running, %d failed, %zu waiting%s\n", spec.tasks[i].name.c_str(),
                  what.c_str(), duration_text(wall_s).c_str(), done, total, running.size(), failed, waiting,
                  eta.c_str());
      if (rc != 0 && !stopped)
        std::printf("    %s\n", last_error_line(task_dir(opt, spec.tasks[i]) / "stderr.txt").c_str());
      std::fflush(stdout);
    }
  }
  const bool interrupted = run::g_stop_requested.load();
  const Aggregate a = aggregate(spec, opt);
  print_final(opt, a, run::wall_clock_s() - t0);
  if (interrupted && !opt.quiet)
    std::printf("sweep: stopped; the same command again goes on from here\n");
  return final_status(a, interrupted);
}

int run_task(const io::SweepSpec& spec, const SweepOptions& opt, int task_index) {
  if (task_index < 0 || static_cast<std::size_t>(task_index) >= spec.tasks.size())
    throw InputError(spec.file.string(), "--task", std::to_string(task_index),
                     "must be a task index in [0, " + std::to_string(spec.tasks.size()) + ")");
  const io::SweepTask& t = spec.tasks[static_cast<std::size_t>(task_index)];
  run::install_stop_handlers();
  const double t0 = run::wall_clock_s();
  const Launched l = launch(spec, opt, t);
  if (l.pid == 0) {
    if (!opt.quiet) std::printf("%s: done before\n", t.name.c_str());
    return kExitOk;
  }
  std::map<pid_t, std::size_t> running{{l.pid, 0}};
  bool forwarded = false;
  for (;;) {
    const auto [pid, status] = poll_child(running, forwarded);
    if (pid == 0) continue;
    const int rc = exit_code_of(status);
    record_finish(spec, opt, t, rc, run::wall_clock_s() - t0, l.resumed);
    if (!opt.quiet) std::printf("%s: exit %d\n", t.name.c_str(), rc);
    return rc;
  }
}

int run_slurm(const io::SweepSpec& spec, const SweepOptions& opt) {
  fs::create_directories(opt.out_dir / "slurm");
  FileLock lock(opt.out_dir / ".sweep.lock");
  write_manifest(spec, opt, "slurm");
  const double t0 = run::wall_clock_s();
  std::string array;
  int pending = 0;
  for (std::size_t i = 0; i < spec.tasks.size(); ++i)
    if (status_of(spec, opt, spec.tasks[i]).kind != Kind::done) {
      array += (pending++ ? "," : "") + std::to_string(i);
    }
  if (pending > 0) {
    const fs::path out = fs::absolute(opt.out_dir).lexically_normal();
    const fs::path script = out / "slurm" / "sweep.sbatch";
    const int threads = threads_of(spec, opt);
    std::string s = "#!/bin/bash\n# Written by pfwheel sweep --executor slurm: one array task per unfinished run.\n";
    s += "#SBATCH --job-name=pfwheel-sweep\n";
    s += "#SBATCH --array=" + array + "\n";
    s += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=" + std::to_string(threads) + "\n";
    s += "#SBATCH --output=" + (out / "slurm" / "task_%a.out").string() + "\n";
    if (!spec.slurm.partition.empty()) s += "#SBATCH --partition=" + spec.slurm.partition + "\n";
    if (!spec.slurm.time_limit.empty()) s += "#SBATCH --time=" + spec.slurm.time_limit + "\n";
    if (spec.slurm.mem_mb > 0) s += "#SBATCH --mem=" + std::to_string(spec.slurm.mem_mb) + "M\n";
    for (const std::string& e : spec.slurm.extra_args) s += "#SBATCH " + e + "\n";
    s += "exec " + shell_quote(fs::absolute(opt.pfwheel).string()) + " sweep " +
         shell_quote(fs::absolute(spec.file).lexically_normal().string()) + " --out " +
         shell_quote(out.string()) + " --threads " + std::to_string(threads) +
         " --quiet --task \"$SLURM_ARRAY_TASK_ID\"\n";
    write_text_atomic(script, s);
    fs::permissions(script, fs::perms::owner_exec, fs::perm_options::add);
    if (!opt.quiet) {
      std::printf("pfwheel %s: sweep %s: %d of %zu runs as a Slurm job array (%s); waiting for it (sbatch --wait)\n",
                  kVersion, spec.file.string().c_str(), pending, spec.tasks.size(), script.string().c_str());
      std::fflush(stdout);
    }
    const std::string cmd = "sbatch --parsable --wait " + shell_quote(script.string());
    const int rc = std::system(cmd.c_str());
    if (rc == -1 || (WIFEXITED(rc) && WEXITSTATUS(rc) == 127))
      throw InputError("", "--executor", "slurm",
                       "sbatch did not run (is Slurm's client installed and on PATH?); use --executor local");
    // sbatch --wait's status is the array's worst; each task's own is in its task.json.
  }
  const Aggregate a = aggregate(spec, opt);
  print_final(opt, a, run::wall_clock_s() - t0);
  return final_status(a, false);
}

int collect(const io::SweepSpec& spec, const SweepOptions& opt) {
  const Aggregate a = aggregate(spec, opt);
  print_final(opt, a, 0.0);
  return final_status(a, false);
}

fs::path manifest_sweep_file(const fs::path& out_dir) {
  const json m = read_json(out_dir / "sweep_manifest.json");
  if (!m.is_object() || !m.contains("sweep_file"))
    throw InputError((out_dir / "sweep_manifest.json").string(), "", "",
                     "no sweep manifest here: --collect takes the --out folder of a sweep");
  return m["sweep_file"].get<std::string>();
}

}  // namespace pfw::sweep
