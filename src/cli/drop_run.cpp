// pfwheel run on a drop test config (top-level `wheel_test`): the rolling drop
// test in silico. Writes OUT/run.h5 (+ run.xdmf), OUT/record.csv (the
// accelerometer in the record interchange format) and OUT/summary.json with
// the identified LSDOF model.
#include "cli/drop_run.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "cli/scene_setup.hpp"
#include "common/format.hpp"
#include "common/input_error.hpp"
#include "common/units.hpp"
#include "ident/identify.hpp"
#include "ident/record.hpp"
#include "io/config_load.hpp"
#include "io/run_writer.hpp"
#include "pfw/version.hpp"
#include "wheel/rolling_drop.hpp"

namespace pfw::cli {

namespace {

// Exit status of a run stopped because spheres left the carcass.
constexpr int kExitEscaped = 3;
// The record starts this long before the release (a hold segment, as the
// thesis's records have before the drop).
constexpr double kRecordLeadS = 0.5;

std::vector<double> sensor_row(const wheel::SensorSample& s) {
  std::vector<double> r{s.time_s, s.accel_arm_mps2, s.accel_record_mps2, s.accel_centre_mps2, s.wheel_angle_rad,
                        s.wheel_speed_rpm, s.pad_force_n};
  r.insert(r.end(), s.carcass_radius_m.begin(), s.carcass_radius_m.end());
  r.push_back(static_cast<double>(s.phase));
  return r;
}

// The energy balance of the whole test: what went in (the energy at the
// start, the motor's work, the potential energy lost) against where it is
// (kinetic, elastic, dissipated), and the relative gap.
nlohmann::json energy_balance(const wheel::SystemEnergy& e0, const wheel::SystemEnergy& e) {
  const double input = e0.kinetic_j + e0.elastic_j + e.motor_work_j + (e0.potential_j - e.potential_j);
  const double output = e.kinetic_j + e.elastic_j + e.dissipated_j - e.stiffness_work_j;
  return {{"input_j", input},
          {"output_j", output},
          {"relative_error", input != 0.0 ? (output - input) / std::fabs(input) : 0.0},
          {"motor_work_j", e.motor_work_j},
          {"potential_lost_j", e0.potential_j - e.potential_j},
          {"kinetic_j", e.kinetic_j},
          {"elastic_j", e.elastic_j},
          {"dissipated_spheres_j", e.dissipated_spheres_j},
          {"dissipated_carcass_j", e.dissipated_carcass_j},
          {"stiffness_work_j", e.stiffness_work_j}};
}

}  // namespace

int run_drop_test(const std::string& config, const std::vector<std::string>& overrides, const std::string& out_dir,
                  int threads_wanted, bool quiet, const std::string& command_line) {
  const wheel::WheelRunConfig cfg = io::load_wheel_config(config, overrides);  // bad input stops here
  const int threads = set_threads(threads_wanted);
  // Building the wheel checks what only shows once the pieces meet (the fill
  // fits, the step is stable): still before anything is written.
  wheel::RollingDrop test(cfg);
  const Simulation& sim = test.sim();
  const std::filesystem::path out = output_dir(config, out_dir);
  const wheel::WheelModel& model = test.model();
  if (!quiet) {
    std::printf("pfwheel %s: rolling drop test %s\n", kVersion, config.c_str());
    std::printf("  %lld spheres (r = %.4g m, %.1f %% of %lld), carcass %s (%zu nodes, link k %.3g N/m), %d threads\n",
                static_cast<long long>(model.spheres), model.sphere_radius_m, cfg.fill.fill_pct,
                static_cast<long long>(cfg.fill.max_count), io::to_string(cfg.carcass.model), model.mesh.nodes_m.size(),
                test.carcass().link_stiffness_n_per_m(), threads);
    std::printf("  %s\n", model.time_step.explanation.c_str());
    std::printf("  %.4g rpm, drop %.4g m, wheel mass %.4g kg; output in %s\n", cfg.drop.rpm, cfg.drop.drop_height_m,
                test.wheel_mass_kg(), out.string().c_str());
  }
  const io::RunInfo info = run_info(sim, model.time_step.rayleigh_time_s, threads, command_line);
  io::RunWriter writer(out, cfg.source_file, cfg.source_text, info);
  const std::size_t n_probe = cfg.drop.radius_probe_angles_deg.size();
  const int sensors = writer.add_table(
      "sensors", {{"time_s"}, {"accel_arm_mps2"}, {"accel_record_mps2"}, {"accel_centre_mps2"}, {"wheel_angle_rad"},
                  {"wheel_speed_rpm"}, {"pad_force_n"}, {"carcass_radius_m", n_probe}, {"phase"}});
  const int wheel_series = writer.add_table(
      "wheel", {{"time_s"}, {"kinetic_j"}, {"potential_j"}, {"elastic_j"}, {"dissipated_j"}, {"motor_work_j"},
                {"balance_j"}, {"hub_centre_m", 3}, {"hub_speed_rpm"}, {"arm_angle_rad"}, {"pad_force_n"},
                {"escaped"}, {"phase"}});
  std::string probes;
  for (double a : cfg.drop.radius_probe_angles_deg) probes += (probes.empty() ? "" : ", ") + format_number(a);
  writer.set_attribute("radius_probe_angles_deg", "[" + probes + "]");
  writer.set_attribute("phase_codes", "0 hold, 1 fall, 2 contact, 3 done");

  install_stop_handlers();
  Progress progress(test.max_time_s(), quiet);
  const double t0 = wall_clock_s();
  const wheel::SystemEnergy e0 = test.energy();
  std::size_t written = 0;
  auto write_wheel_row = [&] {
    const wheel::SystemEnergy e = test.energy();
    const rig::HubState h = test.rig().hub();
    writer.append_row(wheel_series,
                      {test.time_s(), e.kinetic_j, e.potential_j, e.elastic_j, e.dissipated_j, e.motor_work_j,
                       e.balance_j() - e0.balance_j(), h.centre_m.x, h.centre_m.y, h.centre_m.z,
                       units::radps_to_rpm(h.angular_velocity_radps), test.rig().arm_angle_rad(),
                       test.carcass().pad_force_n(), static_cast<double>(test.escaped()),
                       static_cast<double>(test.phase())});
  };
  auto flush_sensors = [&] {
    for (; written < test.samples().size(); ++written) writer.append_row(sensors, sensor_row(test.samples()[written]));
  };
  writer.append_series(sim.sample());
  write_wheel_row();
  writer.write_snapshot(sim.steps_done(), sim.time_s(), sim.particles());
  const std::int64_t series_every = cfg.output.series_every_steps;
  const std::int64_t snap_every = cfg.output.snapshot_every_steps;
  std::string status = "completed";
  int exit_code = kExitOk;
  try {
    while (!test.done()) {
      if (g_stop_requested.load()) { status = "interrupted"; exit_code = kExitInterrupted; break; }
      test.step();
      const std::int64_t s = sim.steps_done();
      if (s % series_every == 0) {
        writer.append_series(sim.sample());
        write_wheel_row();
      }
      if (snap_every > 0 && s % snap_every == 0) {
        flush_sensors();
        writer.write_snapshot(s, sim.time_s(), sim.particles());  // flushes the file
      }
      if (test.escaped() > 0) {
        status = "escaped";
        exit_code = kExitEscaped;
        break;
      }
      progress.update(sim.time_s(), s);
    }
  } catch (const std::runtime_error& e) {  // the wheel never landed
    status = std::string("failed: ") + e.what();
    exit_code = 1;
  }
  progress.finish();
  flush_sensors();
  writer.append_series(sim.sample());
  write_wheel_row();
  writer.write_snapshot(sim.steps_done(), sim.time_s(), sim.particles());
  const double wall = wall_clock_s() - t0;

  // The virtual record: the accelerometer (with the thesis's gain) from
  // kRecordLeadS before the release, in the record interchange format.
  nlohmann::json identified = nullptr;
  std::string ident_note;
  const double mass = test.wheel_mass_kg();
  const double g = std::sqrt(cfg.gravity_mps2[0] * cfg.gravity_mps2[0] + cfg.gravity_mps2[1] * cfg.gravity_mps2[1] +
                             cfg.gravity_mps2[2] * cfg.gravity_mps2[2]);
  if (test.release_time_s() >= 0.0) {
    std::vector<double> accel, angle;
    double t_first = -1.0;
    for (const wheel::SensorSample& s : test.samples()) {
      if (s.time_s < test.release_time_s() - kRecordLeadS - 1e-12) continue;
      if (t_first < 0.0) t_first = s.time_s;
      accel.push_back(s.accel_record_mps2);
      angle.push_back(s.wheel_angle_rad);
    }
    std::map<std::string, std::string> meta{{"rpm", format_number(cfg.drop.rpm)},
                                            {"mass_kg", format_number(mass)},
                                            {"fill_pct", format_number(cfg.fill.fill_pct)},
                                            {"gravity_mps2", format_number(g)},
                                            {"source", "pfwheel virtual accelerometer (gain applied)"},
                                            {"code_version", kVersion},
                                            {"config_file", cfg.source_file},
                                            {"carcass", io::to_string(cfg.carcass.model)},
                                            {"status", status}};
    ident::Record rec = ident::virtual_record(accel, cfg.drop.sample_rate_hz, meta, "virtual", t_first);
    rec.wheel_angle_rad = angle;
    ident::write_record_csv((out / "record.csv").string(), rec);
    try {
      const ident::IdentResult r = ident::identify(rec, ident::IdentOptions{});
      const ident::LsdofParams& p = r.chosen();
      identified = {{"method", ident::method_name(r.method)}, {"zeta", p.zeta},       {"fd_hz", p.fd_hz},
                    {"fn_hz", p.fn_hz},                       {"k_N_per_m", p.k_N_per_m}, {"c_Ns_per_m", p.c_Ns_per_m},
                    {"mass_kg", r.mass_kg},                   {"impact_time_s", r.impact_time_s}};
    } catch (const InputError& e) {
      ident_note = e.what();  // e.g. an interrupted run without a full window
    }
  }
  io::RunSummary sum;
  sum.wall_seconds = wall;
  sum.simulated_seconds = sim.time_s();
  sum.steps = sim.steps_done();
  sum.particle_steps_per_s =
      wall > 0 ? static_cast<double>(sim.steps_done()) * static_cast<double>(sim.particles().size()) / wall : 0.0;
  sum.status = status;
  const wheel::SystemEnergy e = test.energy();
  sum.extra = {{"escaped", test.escaped()},
               {"identified", identified},
               {"wheel_mass_kg", mass},
               {"rpm", cfg.drop.rpm},
               {"fill_pct", cfg.fill.fill_pct},
               {"carcass_model", io::to_string(cfg.carcass.model)},
               {"sphere_radius_m", model.sphere_radius_m},
               {"time_step_s", sim.step_s()},
               {"release_time_s", test.release_time_s()},
               {"impact_time_s", test.impact_time_s()},
               {"steady_at_release", test.steady_reached()},
               {"pad_height_m", test.pad_height_m()},
               {"energy_balance", energy_balance(e0, e)},
               {"neighbour_builds", sim.neighbour_builds()},
               {"peak_rss_mb", peak_rss_mb()}};
  if (!ident_note.empty()) sum.extra["identified_note"] = ident_note;
  writer.finish(sum);
  if (!quiet) {
    std::printf("%s after %.4g s simulated (%lld steps) in %.2f s wall: %.3g particle-steps/s\n", status.c_str(),
                sum.simulated_seconds, static_cast<long long>(sum.steps), wall, sum.particle_steps_per_s);
    std::printf("  released at %.4g s (%s), impact at %.4g s; %lld escaped\n", test.release_time_s(),
                test.steady_reached() ? "steady" : "at spin_max_s, not steady", test.impact_time_s(),
                static_cast<long long>(test.escaped()));
    const nlohmann::json eb = sum.extra["energy_balance"];
    std::printf("  energy: in %.4g J (motor %.4g, potential %.4g), out %.4g J: balance %.3g %%\n",
                eb["input_j"].get<double>(), e.motor_work_j, eb["potential_lost_j"].get<double>(),
                eb["output_j"].get<double>(), 100.0 * eb["relative_error"].get<double>());
    if (!identified.is_null())
      std::printf("  identified (%s): zeta %.4g, fd %.4g Hz, fn %.4g Hz, k %.4g N/m, c %.4g N s/m\n",
                  identified["method"].get<std::string>().c_str(), identified["zeta"].get<double>(),
                  identified["fd_hz"].get<double>(), identified["fn_hz"].get<double>(),
                  identified["k_N_per_m"].get<double>(), identified["c_Ns_per_m"].get<double>());
    else if (!ident_note.empty())
      std::printf("  not identified: %s\n", ident_note.c_str());
    std::printf("  wrote %s/run.h5, run.xdmf, record.csv, summary.json\n", out.string().c_str());
  }
  if (exit_code == kExitEscaped)
    std::fprintf(stderr, "pfwheel: %lld spheres left the carcass at t = %.4g s: the run stopped (exit %d)\n",
                 static_cast<long long>(test.escaped()), sim.time_s(), kExitEscaped);
  return exit_code;
}

}  // namespace pfw::cli
