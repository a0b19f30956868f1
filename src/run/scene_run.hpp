#pragma once
// A scene run (`pfwheel run` on a scene config): load and validate the config,
// read the files it names and build the scene (everything that can fail on
// bad input, before any output), then run it through the run loop, writing
// OUT/run.h5, run.xdmf and summary.json.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/charge_measures.hpp"
#include "core/scene.hpp"
#include "core/scene_config.hpp"
#include "io/checkpoint.hpp"
#include "io/run_writer.hpp"
#include "run/run_context.hpp"

namespace pfw::run {

struct LoadedScene {
  SceneConfig config;
  BuiltScene scene;
};

// Everything that can fail on bad input happens here, before any output
// (also what `pfwheel bench` runs on).
// config_text: the config's text already in memory (a checkpoint's), read
// as if it were config_file's.
LoadedScene load_scene(const std::string& config_file, const std::vector<std::string>& overrides,
                       const std::string* config_text = nullptr);

struct RunResult {
  io::RunSummary summary;  // as written to summary.json
  int exit_code = 0;       // kExitOk, kExitInterrupted, ...
};

// The energy guard's reference (run_loop.hpp): the scene's energy at t = 0,
// and what the solid-body start gave it.
struct SceneStartEnergy {
  double total_j = 0, kinetic_j = 0, potential_j = 0, elastic_j = 0;
  bool set = false;
};

class SceneRun {
public:
  // Loads and builds; throws InputError on bad input (nothing written yet).
  // With request.resume_dir: the config and the state come from that
  // folder's checkpoint.
  explicit SceneRun(RunRequest request);
  const LoadedScene& scene() const { return loaded_; }
  const Simulation& sim() const { return *loaded_.scene.sim; }
  std::int64_t total_steps() const { return total_steps_; }
  int threads() const { return threads_; }
  const std::filesystem::path& out_dir() const { return out_; }
  // Runs to the end (or a stop signal) and writes the outputs.
  RunResult execute();

private:
  RunRequest request_;
  std::optional<io::Checkpoint> resumed_;  // before loaded_: a resumed run loads its config from it
  LoadedScene loaded_;
  int threads_ = 0;
  std::filesystem::path out_;
  std::int64_t total_steps_ = 0;
  ChargeMeasures charge_;  // with charge_measures (restored from a checkpoint when resumed)
  SceneStartEnergy start_energy_;  // restored from a checkpoint when resumed
};

}  // namespace pfw::run
