#pragma once
// The rolling drop test's input: the wheel (rim, carcass, fill), the pad, the
// test sequence and the virtual sensors, as plain structs with documented
// defaults (the YAML loader, src/io/config_load.cpp, fills them; the rig's
// own defaults are in src/rig/rig.hpp). All SI, units in the names. The
// sources of the defaults are in docs/wheel.md.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "core/scene_config.hpp"
#include "rig/rig.hpp"

namespace pfw::wheel {

enum class CarcassModel {
  rigid,      // the mesh turns with the rim: a rotating liner, a mill code's baseline
  chainmail,  // nodes with the chainmail's mass, tension-only links, beads clamped to the rim
};

// How the chainmail's taut links get their stiffness (docs/wheel.md):
//   step_limited   the stiffest an explicit step resolves (carcass.cpp): a
//                  numerical choice, kept to compare with earlier results;
//   ring_geometry  the mail's own: each ring a thin circular steel ring
//                  pulled along a diameter (Roark), the sheet's tensile
//                  stiffness per unit width that of one ring, a link of
//                  length L standing for a strip of width w: k = k_ring w / L
//                  (no mesh or step in it), solved implicitly at that
//                  stiffness (compliant links, chainmail.hpp).
enum class LinkLaw { step_limited, ring_geometry };

// How the carcass's size is set (docs/wheel.md, "The carcass sized from its fill"):
//   as_given   outer_radius_m and bead_half_width_m as written (the 24 in
//              tread and the ASSUMED 8 in between the beads);
//   from_fill  from the thesis's facts: the section ground_width_m wide
//              (10-11 in) that holds the 100 % fill, 21,053 spheres of 0.5 in,
//              at full_solid_fraction ("the most the carcass and rim take");
//              the loader derives outer_radius_m and bead_half_width_m
//              (carcass_sizing.hpp), and the outer diameter is a check.
enum class CarcassSizing { as_given, from_fill };

// Where the fill's spheres start:
//   lattice  the lowest sites of a face-centred cubic lattice (the present fill);
//   random   a relaxed random packing of the whole section (fill_packing.hpp),
//            for fills the lattice cannot place (a reduced wheel's large
//            spheres in a carcass sized to its fill).
enum class FillPlacement { lattice, random };

// 100 % fill of the thesis's wheel: 21,053 spheres of 0.5 in (thesis 2.4.2).
inline constexpr std::int64_t kThesisFullCount = 21053;

// drop: the rolling drop test. spin: the hold only, the wheel never
// released: once the hold is ready (steady, or spin_max_s), the charge is
// measured over charge_revolutions whole revolutions (core/charge_measures.hpp)
// and the run ends; summary.json `charge` (the critical-speed map's runs).
enum class TestMode { drop, spin };

struct CarcassConfig {
  CarcassModel model = CarcassModel::chainmail;
  std::string material = "steel";
  // 24 in outer diameter: the nominal iRings size (brief; thesis abstract).
  double outer_radius_m = 0.3048;
  // Half the bead-to-bead distance. ASSUMED: 4 in (8 in between the beads),
  // a common width of 10 in ATV rims; the thesis gives no bead position, only
  // a 10-11 in ground width.
  double bead_half_width_m = 0.1016;
  // carcass.sizing from_fill: the section's width and the full pack's solid
  // fraction. 10.5 in: the middle of the thesis's 10-11 in ground width
  // (Table 3-1). 0.60: ASSUMED, equal spheres poured and shaken into a
  // container, between random loose packing (0.555) and random close packing
  // (0.64) (Onoda & Liniger 1990; Scott & Kilgour 1969); the thesis gives none.
  CarcassSizing sizing = CarcassSizing::as_given;
  double ground_width_m = 0.2667;
  double full_solid_fraction = 0.60;
  int segments_around = 64;
  int segments_meridian = 24;
  // In-plane shear of the mail (carcass_mesh.hpp): 0 none (a quad net is a
  // mechanism in shear, the present behaviour); > 0 each quad's diagonals
  // lock once it has sheared this many degrees. ASSUMED where set: a 4-in-1
  // weave of 4 mm rings jams at a few tens of degrees (no figure in the
  // thesis); an ingredient to try, not a measured property.
  double shear_lock_angle_deg = 0.0;
  // An out-of-round carcass as built (carcass_mesh.hpp): the tread radius
  // varies as outer_radius_m + amplitude cos(order theta). The thesis's video
  // shows two bulges (order 2; no amplitude given: ASSUMED where set). 0: round.
  int out_of_round_order = 0;
  double out_of_round_amplitude_m = 0.0;
  // ASSUMED: 5 kg/m^2 for a stainless 4 mm-ring mesh; with the 12.5 kg rim
  // and hub (rig.hpp) and 900 kg/m^3 spheres the 90 % wheel weighs 34.5 kg
  // (thesis, Table 4-1: 34.55 kg) and the 80 % wheel 32.5 kg (32.88 kg).
  double areal_density_kg_per_m2 = 5.0;
  // link_law step_limited only: axial stiffness of one taut link, N/m. 0:
  // the stiffest for which the net alone is stable at 4 DEM steps
  // (carcass.cpp), a numerical choice kept to compare with earlier results.
  double link_stiffness_n_per_m = 0.0;
  // Link dashpot as a Kelvin-Voigt relaxation time: each taut link's dashpot
  // is c = k tau (N s/m), a property of the mail (the rings' rattle and
  // friction, ASSUMED), so the net's membrane viscosity k_ring tau does not
  // follow the mesh. (A damping ratio of each link's two-node mode, the old
  // link_damping_ratio, made the dashpot scale with the node mass, i.e.
  // with the mesh size: twice as coarse, twice the damping.) 10 us gives the
  // full-scale mesh of configs/rdt (64 x 24) a mean applied ratio of 0.20,
  // the old value (0.14-0.30 over its links; summary.json
  // carcass.link_damping_ratio_applied), and the 32 x 12 mesh of small.yaml
  // 0.098.
  double link_relaxation_time_s = 1.0e-5;
  LinkLaw link_law = LinkLaw::ring_geometry;
  // The rings (link_law ring_geometry): 4 mm rings (brief, thesis 1.4);
  // ASSUMED 0.8 mm wire, the gauge that a 4-in-1 weave of 4 mm rings of
  // stainless steel needs to weigh the 5 kg/m^2 assumed above
  // (pi^2 d^2 rho / (2 (ID + d)) = 5.2 kg/m^2 for two rings per (ID + d)^2).
  double ring_inner_diameter_m = 0.004;
  double ring_wire_diameter_m = 0.0008;
  // The compliant links' implicit solve: Gauss-Seidel sweeps until no
  // multiplier changes by more than this fraction of the largest.
  double link_solve_tolerance = 1e-4;
  int link_solve_max_sweeps = 200;
  // Radius of the carcass's contact with the pad and the rim, at its nodes:
  // half the 4 mm ring size.
  double node_contact_radius_m = 0.002;
};

struct RimConfig {
  // A 10 in rim, as on the 23 in ATV tyre the wheel was built to match (brief).
  double radius_m = 0.127;
  std::string material = "aluminium";
};

struct FillConfig {
  std::string material = "pp";
  double fill_pct = 90.0;  // % of max_count (thesis: 80 and 90 %)
  // 100 % fill: 21,053 spheres, the most the carcass and rim take (thesis).
  std::int64_t max_count = kThesisFullCount;
  // The sphere radius at max_count = 21,053 (0.5 in spheres). A reduced wheel
  // (smaller max_count) keeps the wheel's size and the charge's volume and
  // mass: radius = sphere_radius_m (21053 / max_count)^(1/3).
  double sphere_radius_m = 0.00635;
  double lattice_jitter_fraction = 0.02;  // of the radius, uniform +-, seeded
  FillPlacement placement = FillPlacement::lattice;
  // The solid volume of the 100 % fill, m^3: kThesisFullCount spheres of
  // sphere_radius_m (a reduced wheel keeps it: its spheres are larger).
  double full_charge_volume_m3() const {
    return static_cast<double>(kThesisFullCount) * 4.0 / 3.0 * std::numbers::pi * sphere_radius_m *
           sphere_radius_m * sphere_radius_m;
  }
};

struct PadConfig {
  std::string material = "hdpe";
};

struct DropConfig {
  double rpm = 0.0;                 // the engine's set speed (thesis: 0, 44, 87, 131)
  double drop_height_m = 0.1524;    // 6 in from the carcass's lowest point to the pad
  // Spin-up while held: at least spin_min_s, then steady once the charge's
  // kinetic energy in the rim frame, averaged over successive windows of one
  // revolution (0.5 s at 0 rpm), changes by less than steady_tolerance of its
  // value (and of the charge's gravitational scale m g R); at most spin_max_s.
  double spin_min_s = 0.5;
  double spin_max_s = 4.0;
  double steady_tolerance = 0.05;
  // Run this long after the first pad contact: the identification stage's 2 s
  // window after the impact it detects (a little after the first contact) and a margin.
  double after_impact_s = 2.2;
  double max_fall_s = 1.0;          // a drop that never lands is an error
  double sample_rate_hz = 500.0;    // the thesis's DAQ rate
  // Anti-alias: Butterworth low-pass applied at the DEM rate before
  // decimation, causal (an analog filter's phase lag, as in a DAQ front end).
  int anti_alias_order = 4;
  double anti_alias_cutoff_hz = 100.0;  // 0.4 of the 250 Hz Nyquist frequency
  // Lab-frame angles (0: ahead along +x, -90: down at the pad) at which the
  // carcass's radius from the hub is sampled, degrees.
  std::vector<double> radius_probe_angles_deg{-90.0, 0.0, 90.0, 180.0};
  // Drops of one condition (the thesis made 30): the hold is computed once,
  // saved (OUT/spun_up.pfwstate) and each drop released from it at its own
  // wheel phase, k / ensemble_drops of a revolution later (of 0.5 s at 0 rpm).
  int ensemble_drops = 1;
  TestMode mode = TestMode::drop;
  // Spin runs: the measuring window after the hold, whole revolutions (of
  // 0.5 s at 0 rpm), and the sampling, degrees of wheel turn between samples.
  int charge_revolutions = 5;
  double charge_sample_deg = 5.0;
};

struct WheelRunConfig {
  std::string source_file, source_text;
  TimeConfig time;                  // duration_s is not used: the sequence decides
  Vec3Array gravity_mps2{0.0, -9.81, 0.0};
  double gravity_magnitude_mps2() const {
    return std::sqrt(gravity_mps2[0] * gravity_mps2[0] + gravity_mps2[1] * gravity_mps2[1] +
                     gravity_mps2[2] * gravity_mps2[2]);
  }
  ContactConfig contact;
  std::vector<MaterialConfig> materials;
  NeighbourConfig neighbour;
  OutputConfig output;
  CarcassConfig carcass;
  RimConfig rim;
  FillConfig fill;
  PadConfig pad;
  DropConfig drop;
  // The arm and hub: rig.hpp has each default and its basis. The drop sets
  // hub_start_m, rpm and step_s; pivot_m is read relative to the hub at the hold.
  rig::RigConfig rig;
};

}  // namespace pfw::wheel
