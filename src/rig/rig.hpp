#pragma once
// The rolling drop test rig in Bullet: the Baja's rear suspension
// arm, swinging freely on a hinge (axis z) about a fixed pivot (or, with
// RigConfig's chassis compliance, a pivot on a chassis mass sprung along y),
// and the hub
// (rim + hub, one rigid body) on a bearing (axis z) at the arm's end, driven by
// a motor that holds a set rpm relative to the lab, as the engine did. The
// accelerometer is a point on the arm. Nothing else is in Bullet: the spheres,
// the carcass and the HDPE pad are the DEM's, and there are no Bullet
// contacts at all (no collision shapes).
//
// Coupling to the DEM (staggered, explicit; one Bullet step per DEM step):
//   1. the DEM places the rim walls from hub() (pose and velocity at step n)
//      and computes the force and torque the spheres and the carcass put on
//      the rim;
//   2. set_load(force, torque) hands them to the rig for the coming step;
//   3. step() advances arm and hub from n to n + 1 under gravity, the motor
//      and that load (held constant over the step);
//   4. hub() gives the pose at n + 1, which places the rim walls for the next
//      DEM step.
// Why that is stable and accurate: the rig's own modes (the arm's swing on the
// wheel's stiffness, a few Hz to tens of Hz) are orders of magnitude slower
// than the DEM step (~5 us, set by the sphere contacts), so the load lags the
// pose by one step of a motion that hardly changes in a step (omega dt ~ 1e-3
// at 30 Hz). The error is of first order in dt over a given time: the load is
// held over the step, so its work F_n . (x_{n+1} - x_n) differs from that of
// the true force by O(k dx^2) per step, and Bullet's semi-implicit
// (symplectic) Euler, stable for any step far below the period of the rig's
// modes, leaves -Q^2 dt^2 / (2 m) per step (Q the force on the swing). The
// energy test finds the balance's residual equal to that defect and halving
// with the step.
//
// Frames and units: the DEM's lab frame, y up, gravity (0, -g, 0), the axle
// along z; SI units in every name. Bullet is used in double precision (Debian
// ships a float64 build; docs/rig.md). Only rig.cpp sees Bullet.
#include <cstdint>
#include <memory>

#include "common/state_archive.hpp"
#include "pfw/kernels/vec3.hpp"

namespace pfw::rig {

// Where the motor's reaction torque goes (docs/rig.md, "Where the motor's
// reaction goes"). arm: a hub motor on the arm, the reaction on the arm (the
// rig of before). ground: the engine on the chassis driving the wheel through
// a chain or CVT, as on the thesis's Baja: the reaction goes to the ground
// (or to the chassis link, which only translates, and so to the ground).
enum class MotorReaction { arm, ground };

// Defaults: a plausible Baja SAE rear trailing arm; the brief gives no arm
// dimensions, so every figure of the arm and the hub is ASSUMED, and a config
// loader should set them (docs/rig.md lists each with its basis).
struct RigConfig {
  // Hinge of the arm, lab frame (a drop test config gives it relative to the
  // hub at the hold, `rig.pivot_m`, and the drop adds hub_start_m). ASSUMED: 0.40 m from the hub, forward of it
  // (-x, the direction of travel for rpm > 0) and placed so that the arm is
  // horizontal when the hub has dropped the brief's 6 in (0.1524 m) from
  // hub_start_m (the thesis: the wheel plane and the accelerometer's axis are
  // vertical when the wheel hits the ground). trailing_pivot_m() computes it.
  k::Vec3 pivot_m{-0.36983001500689480, -0.1524, 0.0};
  // Hub centre when held at the drop height; arm length = |hub_start - pivot|.
  k::Vec3 hub_start_m{0.0, 0.0, 0.0};
  // Accelerometer distance from the pivot / arm length, on the pivot-hub line.
  // Thesis App. A.1.2: the centre-to-accelerometer ratio in free fall, 1.2626,
  // is the gain applied to the readings; on a rigid arm that ratio is the ratio
  // of the distances from the pivot.
  double accelerometer_fraction = 1.0 / 1.2626;
  // ASSUMED: a 3 kg steel arm (Baja trailing arms: 1-1.5 in 4130 tube with
  // plates, 2-4 kg); a uniform slender bar: centre of mass at mid-length and
  // m L^2 / 12 about it (0.04 kg m^2 at L = 0.40 m).
  double arm_mass_kg = 3.0;
  double arm_inertia_kgm2 = 0.04;  // about its centre of mass, about z
  double arm_com_fraction = 0.5;   // centre of mass distance from the pivot / arm length
  // ASSUMED: 12.5 kg of rim and hub, so that with the carcass (5 kg/m^2,
  // wheel_config.hpp) and 900 kg/m^3 spheres the 90 % wheel weighs 34.5 kg
  // (thesis, Table 4-1: 34.55 kg) and the 80 % wheel 32.5 kg (32.88 kg);
  // 0.12 kg m^2 about the axle: 7 kg of 10 in rim as a thin shell at 0.127 m
  // (0.113) plus a 3 kg hub of 0.05 m radius (0.004).
  double hub_mass_kg = 12.5;
  double hub_inertia_kgm2 = 0.12;  // about the axle
  double rpm = 0;                  // motor set speed of the hub about +z (lab), right-handed
  // ASSUMED: the Baja SAE engine (Briggs & Stratton 10 hp, ~19 N m at the
  // crank) through the CVT and gearbox (~30:1 in low) gives ~550 N m at the
  // wheel; 500 N m.
  double motor_max_torque_nm = 500.0;
  // A named ingredient, arm by default (the rig of before, bit for bit).
  // ASSUMED which: the thesis's engine sits on the chassis (ground), but the
  // rig of before put the reaction on the arm.
  MotorReaction motor_reaction = MotorReaction::arm;
  // = the DEM step; the rig takes exactly one Bullet step per DEM step.
  // ASSUMED default 5 us (0.2 of the Rayleigh time of the 12.7 mm
  // polypropylene spheres, 27.6 us); the loader sets it from the DEM's.
  double step_s = 5e-6;
  // Chassis compliance, a named ingredient, off by default (docs/rig.md,
  // "Chassis compliance"). Basis: the thesis's rolling drop test shows a
  // 3-4 Hz peak at every wheel speed while the identified wheel stiffness
  // varies 35-fold, which points to a mode of the rig, not of the wheel: the
  // pivot on a frame that itself moves. 0 (the default): the pivot is rigid
  // ground, the rig of before, bit for bit. > 0: the pivot sits on a chassis
  // mass that moves along y on a linear spring of this stiffness to the
  // ground, preloaded so that it carries the held rig at the start, N/m.
  // ASSUMED where set: the thesis gives neither the frame's mass nor its
  // compliance (suggested values in docs/rig.md).
  double chassis_stiffness_n_per_m = 0;
  // The chassis/frame that carries the pivot, moving vertically, kg; must be
  // > 0 when the stiffness is > 0 (ignored when it is 0). ASSUMED where set:
  // a Baja chassis corner, 40-80 kg.
  double chassis_mass_kg = 0;
  // A linear dashpot in parallel with the chassis spring, N s/m, >= 0
  // (ignored when the stiffness is 0). ASSUMED where set.
  double chassis_damping_ns_per_m = 0;
  // Mass that the DEM hangs on the hub (the wheel's charge and its carcass
  // but the beads), kg, >= 0: counted in the chassis spring's preload only
  // (the spring carries the whole rig at the start). The drop test sets it;
  // not a config key.
  double chassis_carried_mass_kg = 0;
};

// Pivot placed as RigConfig's default: arm_length_m from hub_start_m, forward
// (-x) of it, and horizontal once the hub has dropped drop_m.
k::Vec3 trailing_pivot_m(k::Vec3 hub_start_m, double arm_length_m, double drop_m);

struct HubState {
  k::Vec3 centre_m, velocity_mps, acceleration_mps2;  // acceleration over the last step
  double angle_rad = 0;               // hub angle about +z, lab frame, continuous (not wrapped); 0 at start
  double angular_velocity_radps = 0;  // about +z, lab frame
};

// Energies of arm, hub and (when compliant) chassis. The balance
//   kinetic + potential - motor_work - load_work - pin_work - chassis_damper_work
// is constant up to the integration error (first order in the step);
// potential_j already holds chassis_spring_j (both are conservative: gravity
// and the spring), which is also given on its own. With a rigid pivot the
// chassis terms are 0 and this is the balance of before.
// The motor's work is that of its torque and its reaction: with
// MotorReaction::arm, +T on the hub and -T on the arm, T x (the hub's angle
// relative to the arm); with MotorReaction::ground, +T on the hub and -T on
// the ground (or the chassis, which does not rotate), where the reaction does
// no work: T x (the hub's absolute angle increment).
struct RigEnergy {
  double kinetic_j = 0;     // arm, hub (its spin included) and chassis
  double potential_j = 0;   // arm, hub and chassis in gravity, plus chassis_spring_j; zero at start
  double motor_work_j = 0;  // sum of motor torque x hub angle increment (relative to the arm, or absolute: above)
  double load_work_j = 0;   // sum of F . (hub displacement) + torque x (hub angle increment): the loads set by set_load
  double pin_work_j = 0;    // <= 0: the swing energy taken when set_held(true) caught a moving arm or chassis (0 in a drop)
  // The preloaded chassis spring's elastic energy relative to the start,
  // k q^2 / 2 - W q (q: chassis_displacement_m(), W the preload); may be < 0.
  // Part of potential_j.
  double chassis_spring_j = 0;
  // <= 0: the chassis dashpot's work on the chassis, sum of -c qdot_n (q_n+1 - q_n);
  // minus the energy it dissipated.
  double chassis_damper_work_j = 0;
};

class Rig {
 public:
  // Starts held, the hub spinning at rpm. Throws std::invalid_argument on a
  // config that cannot describe a rig (names the field).
  Rig(const RigConfig& cfg, k::Vec3 gravity_mps2);
  ~Rig();
  Rig(Rig&&) noexcept;
  Rig& operator=(Rig&&) noexcept;
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  // held: the arm is pinned (the rope and pin); the motor still drives the
  // hub. The rig starts held at its start angle; holding again after a
  // release pins the arm where it is, at rest (pin_work_j takes its swing).
  // A compliant chassis is pinned with it (at its start, q = 0, from the
  // start; where it is when caught again): the DEM's hold then spins up on a
  // still pivot, and the chassis moves from the release on.
  void set_held(bool held);
  bool held() const;
  // DEM loads for the coming step, lab frame; the force acts at the hub centre.
  // They stay until set again.
  void set_load(k::Vec3 force_on_hub_n, double torque_on_hub_about_axle_nm);
  void step();  // one step of cfg.step_s

  HubState hub() const;
  // Angle of the pivot-to-hub line about +z from the lab's +x axis,
  // continuous. With the default geometry: the arm's elevation, 0 horizontal.
  double arm_angle_rad() const;
  double arm_length_m() const;
  k::Vec3 accelerometer_position_m() const;
  // Vertical (y) acceleration of the accelerometer point over the last step,
  // m/s^2, in the convention of the records (docs/identification.md,
  // ident::Record::accel_mps2): the kinematic acceleration, 0 at rest and
  // about -g in free fall, as the AC-coupled piezo reads it (no static g).
  // This is the raw reading at the accelerometer, before the thesis's gain.
  double accelerometer_vertical_mps2() const;
  // The reading with the thesis's gain applied (x 1 / accelerometer_fraction,
  // 1.2626 by default): the hub centre's vertical acceleration, which is what
  // the thesis's records hold and what a virtual record's accel_mps2 takes.
  // With a compliant chassis the gain, exact only for a fixed pivot, also
  // scales the pivot's own acceleration: the record is then
  // a_pivot / fraction + (a_hub - a_pivot), as the thesis's processing would
  // have made it of such a rig.
  double accelerometer_record_mps2() const;
  double motor_torque_nm() const;  // torque the motor applied over the last step (on the hub, about +z)
  RigEnergy energy() const;
  // (I of arm + hub about the pivot) / L^2: the lumped mass a vertical force at
  // the hub sees while the arm is horizontal (the default rig at touch-down;
  // at elevation phi it is this / cos^2 phi). The hub's spin inertia is not in
  // it: the bearing passes through the hub's centre of mass, so the arm's swing
  // does not spin the hub. A compliant chassis is not in it either (it is the
  // arm and hub about the pivot, as if the pivot were fixed); docs/rig.md
  // gives the two-mass model with the chassis.
  double effective_vertical_mass_kg() const;
  // Gravity's pull on arm + hub expressed at the hub for a horizontal arm:
  // g (m_hub + arm_com_fraction m_arm). Divided by effective_vertical_mass_kg()
  // it is the hub's free-fall acceleration there: 1.037 g with the defaults,
  // not g, since a uniform arm on its own would swing its end down at 1.5 g.
  double effective_vertical_weight_n() const;
  // The chassis's vertical displacement from its start (positive up), m: the
  // pivot is at cfg.pivot_m + (0, this, 0). 0 with a rigid pivot.
  double chassis_displacement_m() const;
  // Its largest |value| over the steps taken unheld, m (the fall and the
  // contact of a drop; 0 with a rigid pivot).
  double chassis_max_abs_displacement_m() const;
  double time_s() const;  // steps taken x step_s
  std::int64_t steps() const;
  const RigConfig& config() const;
  // The rig's state (common/state_archive.hpp): the two joints' angles and
  // rates (all of a fixed-base multibody's state in Bullet: no contacts, no
  // warm-started constraints, no sleeping), the pin, the load and the
  // running works; with a compliant chassis (stiffness > 0 in the config,
  // which is part of a checkpoint) also the chassis joint's position and
  // rate, its pin, its damper's work and its peak, after the rest, so that
  // a rigid-pivot rig's state is the one of before. A rig built from the
  // same config and given it steps on bit for bit.
  void save_state(state::Writer& w) const;
  void load_state(state::Reader& r);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// sizeof(btScalar) of the Bullet the rig is built against (8: double).
int bullet_scalar_bytes();

}  // namespace pfw::rig
