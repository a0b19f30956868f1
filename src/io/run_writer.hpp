#pragma once
// The output of one run: out_dir/run.h5 (HDF5: a time series and particle
// snapshots), run.xdmf (an XDMF 3 sidecar so ParaView opens the snapshots)
// and summary.json. Layout, shapes and units: docs/output_format.md.
//
// While the run goes the HDF5 file is out_dir/run.h5.partial; finish() gives
// it its final name. A run that is killed, or whose writer is destroyed without
// finish(), leaves run.h5.partial with every series row and snapshot written up
// to the last snapshot (each snapshot flushes the file), and no run.h5,
// run.xdmf or summary.json.
//
// HDF5 stays inside this file's .cpp: no HDF5 header is included here.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/state_archive.hpp"
#include "core/diagnostics.hpp"
#include "core/particles.hpp"
#include "core/scene_config.hpp"

namespace pfw::io {

struct RunInfo {
  std::string code_version;           // pfw::kVersion
  int threads = 1;
  double time_step_s = 0.0;
  double rayleigh_time_s = 0.0;
  std::int64_t particles = 0;
  std::vector<std::string> wall_names;  // config order; one /series/walls/<name> group each
  std::string command_line;
  bool compress_snapshots = true;     // OutputConfig::compress_snapshots
};

struct RunSummary {
  double wall_seconds = 0.0;
  double simulated_seconds = 0.0;
  std::int64_t steps = 0;
  double particle_steps_per_s = 0.0;
  std::string status = "completed";   // "completed", "interrupted", "escaped", "failed: <why>"
  nlohmann::json extra = nlohmann::json::object();  // merged into summary.json's top level
};

class RunWriter {
public:
  // Creates out_dir if needed and opens out_dir/run.h5.partial (replacing one
  // left by an earlier run). Writes the config and run info as root
  // attributes at once, with status "running". Throws std::runtime_error if
  // the file cannot be created.
  RunWriter(const std::filesystem::path& out_dir, const SceneConfig& cfg, const RunInfo& info);
  // The same for any config: its file name and its text (as stored).
  RunWriter(const std::filesystem::path& out_dir, const std::string& config_file, const std::string& config_text,
            const RunInfo& info);
  // Resumes the writer of a run from its checkpoint (writer_state, from
  // save_state): reopens run.h5.partial (or the run.h5 of a run stopped by a
  // signal), drops the series rows, table rows and snapshots written after
  // the checkpoint (the resumed run writes them again) and goes on. Tables
  // are added again with add_table, in the same order. Throws InputError
  // when the file is missing or does not open.
  struct ResumeTag {};
  RunWriter(ResumeTag, const std::filesystem::path& out_dir, const std::string& config_file, const RunInfo& info,
            const std::string& writer_state);
  // Without finish(): closes the file and leaves run.h5.partial.
  ~RunWriter();
  // The metadata cache's size, bytes (HDF5's accounting), and how many times
  // a flush has reopened the file to empty it: each flush past a bound does,
  // so memory does not grow with the number of snapshots.
  std::size_t metadata_cache_bytes() const;
  // The bound: 2 MiB of HDF5's accounting, about 60 snapshots of small.yaml
  // and 20 MB of resident memory.
  static constexpr std::size_t kMetadataCacheBoundBytes = std::size_t{2} << 20;
  std::int64_t file_reopens() const;
  // The rows and snapshots written so far (for a checkpoint; flush() first).
  void save_state(state::Writer& w) const;
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  // One row of /series. s.wall_loads must have one entry per RunInfo wall name.
  void append_series(const SeriesSample& s);
  // A surface or a net beside the particles in a snapshot (the carcass, its
  // links, the rim): its vertices now, its cells (triangles, nodes_per_cell
  // 3, or links, 2; the same every snapshot of a run) and per-cell values
  // (name with its unit's suffix, one value per cell).
  struct MeshFrame {
    std::string name;
    std::vector<double> vertices_m;           // x, y, z of each vertex
    std::vector<std::int64_t> cells;          // nodes_per_cell vertex indices per cell
    int nodes_per_cell = 3;
    std::vector<std::pair<std::string, std::vector<double>>> cell_values;
  };
  // /snapshots/<index, 7 digits> with the particles sorted by id, and each
  // mesh's vertices and cell values under /snapshots/<k>/meshes/<name>/
  // (its cells once, in /meshes/<name>/cells); flushes the file. A run gives
  // the same meshes (names, sizes, values) at every snapshot.
  void write_snapshot(std::int64_t step, double time_s, const Particles& p,
                      const std::vector<MeshFrame>& meshes = {});
  // An extra table (e.g. /sensors): one extendible dataset per column under
  // `group`, each 1-D (width 0) or rows of `width` values; rows are appended
  // with append_row (all columns' values in order) and flushed with the
  // snapshots. Units belong in the column names. Returns the table's handle.
  // A table column: its name (with its unit's suffix), its width (0: one
  // value per row), whether it holds whole numbers (counts, codes: written
  // as int64) and, for codes, what each means (its `codes` attribute).
  struct Column {
    Column(std::string n, std::size_t w = 0, bool is_integer = false, std::string code_meanings = {})
        : name(std::move(n)), width(w), integer(is_integer), codes(std::move(code_meanings)) {}
    std::string name;
    std::size_t width = 0;
    bool integer = false;
    std::string codes;
  };
  int add_table(const std::string& group, const std::vector<Column>& columns);
  void append_row(int table, const std::vector<double>& values);
  // A numeric or text attribute on the root group (run facts known only at the end).
  void set_attribute(const std::string& name, double value);
  void set_attribute(const std::string& name, const std::vector<double>& values);
  void set_attribute(const std::string& name, const std::string& value);
  // Flushes the file (also done by each snapshot).
  void flush();
  // A resume rebuilds run.h5.partial from the file its checkpoint points
  // into and keeps that file, as kResumeSourceName, until a checkpoint of the
  // rebuilt file is on disk (or the run completes): a resume stopped before
  // its first checkpoint is then resumed from it again. Call after each
  // checkpoint is written, and after a completed run removes its checkpoint.
  void discard_resume_source();
  static constexpr const char* kResumeSourceName = ".run.h5.before_resume";
  // Writes the final attributes, closes and renames the file to run.h5, then
  // writes run.xdmf and summary.json (both atomically). Call once.
  void finish(const RunSummary& s);

  const std::filesystem::path& out_dir() const;
  // Writes `j` (pretty-printed) to `path` atomically (write then rename).
  static void write_summary_json(const std::filesystem::path& path, const nlohmann::json& j);

private:
  void write_meshes(std::int64_t snapshot_group, const std::vector<MeshFrame>& meshes);  // an HDF5 hid_t
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pfw::io
