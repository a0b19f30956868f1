#include "run/timing_report.hpp"

namespace pfw::run {

nlohmann::json stage_seconds_json(const StageTiming& t) {
  return {{"integrate", t.integrate_s},
          {"rebuild_check", t.rebuild_check_s},
          {"rebuild", t.rebuild_s},
          {"pair_forces", t.pair_forces_s},
          {"particle_pass", t.particle_pass_s}};
}

nlohmann::json stage_seconds_json(const wheel::DropStageTiming& t) {
  return {{"steps", t.steps},
          {"neighbour_builds", t.neighbour_builds},
          {"neighbour_builds_for_meshes", t.neighbour_builds_for_meshes},
          {"rig", t.rig_s},
          {"carcass", t.carcass_s},   {"mesh_update", t.mesh_update_s},
          {"dem", t.dem_s},           {"dem_split", stage_seconds_json(t.dem)},
          {"sensors", t.sensors_s},   {"escapes", t.escapes_s},
          {"sequence", t.sequence_s}, {"total", t.total_s()}};
}

nlohmann::json stage_seconds_by_phase_json(const wheel::RollingDrop& drop) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t p = 0; p < drop.timing().size(); ++p)
    if (drop.timing()[p].steps > 0)
      j[wheel::phase_name(static_cast<wheel::DropPhase>(p))] = stage_seconds_json(drop.timing()[p]);
  j["all"] = stage_seconds_json(drop.timing_total());
  return j;
}

}  // namespace pfw::run
