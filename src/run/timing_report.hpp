#pragma once
// Where a run's time went, as JSON (bench reports, drop test summaries).
#include <nlohmann/json.hpp>

#include "core/simulation.hpp"
#include "wheel/rolling_drop.hpp"

namespace pfw::run {

// {"integrate": s, "rebuild_check": s, "rebuild": s, "pair_forces": s, "particle_pass": s}
nlohmann::json stage_seconds_json(const StageTiming& t);
// {"steps": n, "rig": s, "carcass": s, "mesh_update": s, "dem": s, "dem_split": {...}, "sensors": s,
//  "escapes": s, "sequence": s, "total": s}
nlohmann::json stage_seconds_json(const wheel::DropStageTiming& t);
// The same per phase of the sequence that took steps ("hold", "fall", "contact"), and "all".
nlohmann::json stage_seconds_by_phase_json(const wheel::RollingDrop& drop);

}  // namespace pfw::run
