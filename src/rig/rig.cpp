#include "rig/rig.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <LinearMath/btScalar.h>

#include "common/units.hpp"

// The rig needs double: float resolves positions of ~0.5 m to 6e-8 m, and so
// a 5 us step's displacement (~1e-5 m) to ~0.3 %.
static_assert(sizeof(btScalar) == sizeof(double), "the rig needs Bullet's double-precision build (BT_USE_DOUBLE_PRECISION)");

namespace pfw::rig {
namespace {

btVector3 bt(k::Vec3 v) { return {v.x, v.y, v.z}; }
k::Vec3 vec(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

void require(bool ok, const char* field, const std::string& rule) {
  if (!ok) throw std::invalid_argument(std::string("rig: ") + field + ": " + rule);
}
bool finite(k::Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void validate(const RigConfig& c, k::Vec3 g) {
  require(finite(c.pivot_m), "pivot_m", "must be finite");
  require(finite(c.hub_start_m), "hub_start_m", "must be finite");
  require(c.pivot_m.z == c.hub_start_m.z, "hub_start_m", "must share z with pivot_m (the arm swings in the wheel's plane)");
  require(k::norm(c.hub_start_m - c.pivot_m) > 0, "hub_start_m", "must differ from pivot_m");
  require(std::isfinite(c.accelerometer_fraction) && c.accelerometer_fraction > 0, "accelerometer_fraction", "must be > 0");
  require(std::isfinite(c.arm_mass_kg) && c.arm_mass_kg > 0, "arm_mass_kg", "must be > 0");
  require(std::isfinite(c.arm_inertia_kgm2) && c.arm_inertia_kgm2 > 0, "arm_inertia_kgm2", "must be > 0");
  require(std::isfinite(c.arm_com_fraction) && c.arm_com_fraction >= 0, "arm_com_fraction", "must be >= 0");
  require(std::isfinite(c.hub_mass_kg) && c.hub_mass_kg > 0, "hub_mass_kg", "must be > 0");
  require(std::isfinite(c.hub_inertia_kgm2) && c.hub_inertia_kgm2 > 0, "hub_inertia_kgm2", "must be > 0");
  require(std::isfinite(c.rpm), "rpm", "must be finite");
  require(std::isfinite(c.motor_max_torque_nm) && c.motor_max_torque_nm >= 0, "motor_max_torque_nm", "must be >= 0");
  require(std::isfinite(c.step_s) && c.step_s > 0, "step_s", "must be > 0");
  require(c.motor_reaction == MotorReaction::arm || c.motor_reaction == MotorReaction::ground, "motor_reaction",
          "must be arm or ground");
  require(std::isfinite(c.chassis_stiffness_n_per_m) && c.chassis_stiffness_n_per_m >= 0, "chassis_stiffness_n_per_m",
          "must be >= 0");
  require(std::isfinite(c.chassis_mass_kg) && c.chassis_mass_kg >= 0, "chassis_mass_kg", "must be >= 0");
  require(!(c.chassis_stiffness_n_per_m > 0) || c.chassis_mass_kg > 0, "chassis_mass_kg",
          "must be > 0 when chassis_stiffness_n_per_m > 0 (the chassis on the spring needs a mass)");
  require(std::isfinite(c.chassis_carried_mass_kg) && c.chassis_carried_mass_kg >= 0, "chassis_carried_mass_kg",
          "must be >= 0");
  require(std::isfinite(c.chassis_damping_ns_per_m) && c.chassis_damping_ns_per_m >= 0, "chassis_damping_ns_per_m",
          "must be >= 0");
  require(finite(g), "gravity_mps2", "must be finite");
}

}  // namespace

k::Vec3 trailing_pivot_m(k::Vec3 hub_start_m, double arm_length_m, double drop_m) {
  if (!(arm_length_m > std::abs(drop_m)))
    throw std::invalid_argument("rig: trailing_pivot_m: the arm must be longer than the drop");
  return hub_start_m + k::Vec3{-std::sqrt(arm_length_m * arm_length_m - drop_m * drop_m), -drop_m, 0.0};
}

int bullet_scalar_bytes() { return int(sizeof(btScalar)); }

// btMultiBody rather than btRigidBody + btHingeConstraint: in reduced
// coordinates (Featherstone's articulated-body algorithm) the two hinges hold
// exactly by construction, with no iterative constraint solver, no joint
// drift and no Baumgarte (ERP) correction putting energy in or taking it out;
// the energy balance then measures only the time integration and the
// coupling. Its joint coordinates are also the continuous arm and hub angles
// the DEM needs.
//
// With a compliant chassis the multibody gets an extra first link: a
// prismatic joint along y at the pivot (the chassis, its centre of mass on
// the pivot), with the arm's hinge on it and the hub on the arm. Its spring
// and dashpot are a joint force set every step, F = W - k q - c qdot, q = 0 at
// the start; the preload W = -g_y (m_chassis + m_arm + m_hub + the mass the
// DEM hangs on the hub) is the static reaction of the held rig with its
// wheel, so the spring carries it from t = 0 and nothing jumps at the start.
struct Rig::Impl {
  RigConfig cfg;
  k::Vec3 gravity;
  k::Vec3 r0;             // pivot to hub at the start
  double length_m = 0, angle0_rad = 0;
  double omega_set_radps = 0;
  bool chassis = false;   // cfg.chassis_stiffness_n_per_m > 0
  bool ground_reaction = false;  // cfg.motor_reaction == ground
  int chassis_link = -1, arm_link = 0, hub_link = 1;  // Bullet link indices (the chassis first when present)
  double preload_n = 0;   // W, the spring's force at q = 0, along +y

  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::unique_ptr<btMultiBody> body;

  bool held = true;
  double hold_q_arm = 0;  // arm joint angle the pin holds
  double hold_q_chassis = 0;  // chassis displacement the pin holds
  k::Vec3 load_force_n;
  double load_torque_nm = 0;
  std::int64_t steps = 0;

  // State after the last step (read from Bullet) and what the step produced.
  HubState hub;
  k::Vec3 arm_com_m, arm_com0_m, accel_velocity_mps;
  double accel_vertical_mps2 = 0;
  double motor_torque_nm = 0;
  double motor_work_j = 0, load_work_j = 0, pin_work_j = 0;
  double chassis_damper_work_j = 0, chassis_max_abs_m = 0;

  Impl(const RigConfig& c, k::Vec3 g) : cfg(c), gravity(g) {
    r0 = cfg.hub_start_m - cfg.pivot_m;
    length_m = k::norm(r0);
    angle0_rad = std::atan2(r0.y, r0.x);
    omega_set_radps = units::rpm_to_radps(cfg.rpm);
    chassis = cfg.chassis_stiffness_n_per_m > 0;
    ground_reaction = cfg.motor_reaction == MotorReaction::ground;
    if (chassis) {
      chassis_link = 0, arm_link = 1, hub_link = 2;
      preload_n = -gravity.y * (cfg.chassis_mass_kg + cfg.arm_mass_kg + cfg.hub_mass_kg + cfg.chassis_carried_mass_kg);
    }

    // Fixed base at the pivot (its mass is never used); link 0 the arm, its
    // frame at its centre of mass; link 1 the hub, its centre on the bearing.
    // Both joints revolute about z; joint angles 0 at the start pose. With a
    // compliant chassis, link 0 is the chassis (prismatic along y, 0 at the
    // start) and the arm and hub are links 1 and 2.
    const double f = cfg.arm_com_fraction;
    body = std::make_unique<btMultiBody>(chassis ? 3 : 2, btScalar(1), btVector3(1, 1, 1), true, false);
    body->setBasePos(bt(cfg.pivot_m));
    body->setWorldToBaseRot(btQuaternion::getIdentity());
    const btVector3 z(0, 0, 1);
    const double ia = cfg.arm_inertia_kgm2, ih = cfg.hub_inertia_kgm2;
    // The chassis translates only (its rotation is the fixed base's), so its
    // inertia never acts: a 0.1 m radius of gyration keeps it physical.
    if (chassis)
      body->setupPrismatic(chassis_link, cfg.chassis_mass_kg, btVector3(1, 1, 1) * (0.01 * cfg.chassis_mass_kg), -1,
                           btQuaternion::getIdentity(), btVector3(0, 1, 0), btVector3(0, 0, 0), btVector3(0, 0, 0),
                           true);
    // Only the z inertias act (the motion is planar, every angular velocity
    // along z); the others are set to keep the tensors physical.
    body->setupRevolute(arm_link, cfg.arm_mass_kg, btVector3(ia, ia, ia), chassis ? chassis_link : -1,
                        btQuaternion::getIdentity(), z, btVector3(0, 0, 0), bt(f * r0), true);
    body->setupRevolute(hub_link, cfg.hub_mass_kg, btVector3(0.5 * ih, 0.5 * ih, ih), arm_link,
                        btQuaternion::getIdentity(), z, bt((1.0 - f) * r0), btVector3(0, 0, 0), true);
    body->finalizeMultiDof();
    // Bullet's defaults damp every multibody (0.04) and clamp coordinate
    // rates at 100 rad/s: the rig has neither.
    body->setLinearDamping(0);
    body->setAngularDamping(0);
    body->setMaxCoordinateVelocity(std::numeric_limits<btScalar>::max());
    body->setHasSelfCollision(false);
    body->setJointVel(hub_link, omega_set_radps);  // the arm is at rest: lab rate = joint rate
    world.setGravity(bt(gravity));
    world.addMultiBody(body.get());
    pin();  // held from the start; the pose then comes from the same path every held step gives it
    read_state();
    arm_com0_m = arm_com_m;
  }
  ~Impl() { world.removeMultiBody(body.get()); }

  double q_arm() const { return body->getJointPos(arm_link); }
  double q_hub() const { return body->getJointPos(hub_link); }  // relative to the arm
  double qd_arm() const { return body->getJointVel(arm_link); }
  double qd_hub() const { return body->getJointVel(hub_link); }
  double q_chassis() const { return chassis ? double(body->getJointPos(chassis_link)) : 0.0; }  // along +y
  double qd_chassis() const { return chassis ? double(body->getJointVel(chassis_link)) : 0.0; }
  // Arm-frame offsets (from the arm's centre of mass) of points on the pivot-hub line.
  btVector3 on_arm(double fraction_of_length) const { return bt((fraction_of_length - cfg.arm_com_fraction) * r0); }
  // Velocity of a point of the arm: rotation about the pivot, plus the
  // chassis's vertical velocity where the pivot moves with it.
  k::Vec3 arm_point_velocity(k::Vec3 p) const {
    if (!chassis) return k::cross(k::Vec3{0, 0, qd_arm()}, p - cfg.pivot_m);
    const k::Vec3 pivot = cfg.pivot_m + k::Vec3{0, q_chassis(), 0};
    return k::cross(k::Vec3{0, 0, qd_arm()}, p - pivot) + k::Vec3{0, qd_chassis(), 0};
  }

  void read_state() {
    // The bearing as a point of the arm: the same place as the hub link's
    // origin, without the round trip through the hub's spin angle.
    hub.centre_m = vec(body->localPosToWorld(arm_link, on_arm(1.0)));
    hub.velocity_mps = arm_point_velocity(hub.centre_m);
    hub.angle_rad = q_arm() + q_hub();
    hub.angular_velocity_radps = qd_arm() + qd_hub();
    arm_com_m = vec(body->localPosToWorld(arm_link, btVector3(0, 0, 0)));
    accel_velocity_mps = arm_point_velocity(accelerometer_position());
  }
  k::Vec3 accelerometer_position() const { return vec(body->localPosToWorld(arm_link, on_arm(cfg.accelerometer_fraction))); }

  double kinetic_j() const {
    const k::Vec3 va = arm_point_velocity(arm_com_m);
    const double arm_hub_j = 0.5 * (cfg.arm_mass_kg * k::norm2(va) + cfg.arm_inertia_kgm2 * qd_arm() * qd_arm() +
                                    cfg.hub_mass_kg * k::norm2(hub.velocity_mps) +
                                    cfg.hub_inertia_kgm2 * hub.angular_velocity_radps * hub.angular_velocity_radps);
    if (!chassis) return arm_hub_j;
    return arm_hub_j + 0.5 * cfg.chassis_mass_kg * qd_chassis() * qd_chassis();
  }
  // The preloaded spring's energy from the start: its force W - k q is -dU/dq.
  double chassis_spring_j() const {
    const double q = q_chassis();
    return chassis ? 0.5 * cfg.chassis_stiffness_n_per_m * q * q - preload_n * q : 0.0;
  }
  double potential_j() const {
    const double arm_hub_j = -(cfg.arm_mass_kg * k::dot(gravity, arm_com_m - arm_com0_m) +
                               cfg.hub_mass_kg * k::dot(gravity, hub.centre_m - cfg.hub_start_m));
    if (!chassis) return arm_hub_j;
    return arm_hub_j - cfg.chassis_mass_kg * gravity.y * q_chassis() + chassis_spring_j();
  }

  // The pin: after Bullet's step the arm is put back at the held angle at
  // rest, exactly; the hub keeps its lab angle and rate (its bearing is free
  // of the arm's motion), so the motor sees the same hub as if the arm had
  // never moved. A Bullet joint-limit or motor constraint would hold it only
  // to its solver's tolerance.
  // A compliant chassis is pinned the same way, at hold_q_chassis at rest
  // (it only translates, so the hub's lab angle and rate are the joints' sums
  // as before).
  void pin() {
    const double th = q_arm() + q_hub(), w = qd_arm() + qd_hub();
    if (chassis) {
      body->setJointPos(chassis_link, hold_q_chassis);
      body->setJointVel(chassis_link, 0);
    }
    body->setJointPos(arm_link, hold_q_arm);
    body->setJointVel(arm_link, 0);
    body->setJointPos(hub_link, th - hold_q_arm);
    body->setJointVel(hub_link, w);
  }

  void step() {
    const double dt = cfg.step_s;
    // The motor: a velocity servo on the hub's lab rate, the stiffest stable
    // one (dead-beat: gain I_hub / dt), torque-limited. Causal: it acts on the
    // measured rate only, so a load torque T leaves a steady error T dt / I_hub
    // (1e-3 rad/s for 25 N m at 5 us).
    motor_torque_nm = std::clamp(cfg.hub_inertia_kgm2 * (omega_set_radps - hub.angular_velocity_radps) / dt,
                                 -cfg.motor_max_torque_nm, cfg.motor_max_torque_nm);
    body->addLinkForce(hub_link, bt(load_force_n));
    body->addLinkTorque(hub_link, btVector3(0, 0, load_torque_nm));
    body->addJointTorque(hub_link, motor_torque_nm);  // +T on the hub, -T on the arm
    // The engine on the chassis: the same torque on the arm's hinge, +T on
    // the arm (cancelling the hub joint's -T) and -T on its parent, the fixed
    // base or the chassis link (which only translates: its prismatic joint
    // passes it to the ground). The test RigMotorReaction.* checks the signs.
    if (ground_reaction) body->addJointTorque(arm_link, motor_torque_nm);
    // The chassis spring and dashpot, from the state at n and held over the
    // step like the load.
    const double q_chassis_before = q_chassis();
    const double damper_n = -cfg.chassis_damping_ns_per_m * qd_chassis();
    if (chassis)
      body->addJointTorque(chassis_link, preload_n - cfg.chassis_stiffness_n_per_m * q_chassis_before + damper_n);

    const HubState before = hub;
    const k::Vec3 accel_velocity_before = accel_velocity_mps;
    const double q_hub_before = q_hub();
    const double q_arm_before = q_arm();
    world.stepSimulation(dt, 0);  // maxSubSteps 0: exactly one step of dt
    if (held) pin();
    ++steps;
    read_state();
    if (chassis) {
      chassis_damper_work_j += damper_n * (q_chassis() - q_chassis_before);
      if (!held) chassis_max_abs_m = std::max(chassis_max_abs_m, std::fabs(q_chassis()));
    }

    hub.acceleration_mps2 = (1.0 / dt) * (hub.velocity_mps - before.velocity_mps);
    accel_vertical_mps2 = (accel_velocity_mps.y - accel_velocity_before.y) / dt;
    // The reaction on the arm works on the hub's angle relative to it; on the
    // ground it does no work, and the motor's work is on the absolute angle.
    if (ground_reaction)
      motor_work_j += motor_torque_nm * ((q_hub() - q_hub_before) + (q_arm() - q_arm_before));
    else
      motor_work_j += motor_torque_nm * (q_hub() - q_hub_before);
    load_work_j += k::dot(load_force_n, hub.centre_m - before.centre_m) +
                   load_torque_nm * (hub.angle_rad - before.angle_rad);
  }
};

Rig::Rig(const RigConfig& cfg, k::Vec3 gravity_mps2) {
  validate(cfg, gravity_mps2);
  impl_ = std::make_unique<Impl>(cfg, gravity_mps2);
}
Rig::~Rig() = default;
Rig::Rig(Rig&&) noexcept = default;
Rig& Rig::operator=(Rig&&) noexcept = default;

void Rig::set_held(bool held) {
  Impl& m = *impl_;
  if (held && !m.held) {  // caught where it is: the arm's swing energy (and the chassis's) goes to the pin
    const double kinetic_before_j = m.kinetic_j();
    m.hold_q_arm = m.q_arm();
    m.hold_q_chassis = m.q_chassis();
    m.pin();
    m.read_state();
    m.pin_work_j += m.kinetic_j() - kinetic_before_j;
  }
  m.held = held;
}
bool Rig::held() const { return impl_->held; }

void Rig::set_load(k::Vec3 force_on_hub_n, double torque_on_hub_about_axle_nm) {
  impl_->load_force_n = force_on_hub_n;
  impl_->load_torque_nm = torque_on_hub_about_axle_nm;
}

void Rig::step() { impl_->step(); }

HubState Rig::hub() const { return impl_->hub; }
double Rig::arm_angle_rad() const { return impl_->angle0_rad + impl_->q_arm(); }
double Rig::arm_length_m() const { return impl_->length_m; }
k::Vec3 Rig::accelerometer_position_m() const { return impl_->accelerometer_position(); }
double Rig::accelerometer_vertical_mps2() const { return impl_->accel_vertical_mps2; }
double Rig::accelerometer_record_mps2() const {
  return impl_->accel_vertical_mps2 / impl_->cfg.accelerometer_fraction;
}
double Rig::motor_torque_nm() const { return impl_->motor_torque_nm; }

RigEnergy Rig::energy() const {
  const Impl& m = *impl_;
  return {m.kinetic_j(),   m.potential_j(),      m.motor_work_j,           m.load_work_j,
          m.pin_work_j,    m.chassis_spring_j(), m.chassis_damper_work_j};
}

double Rig::effective_vertical_mass_kg() const {
  const RigConfig& c = impl_->cfg;
  const double l = impl_->length_m, lc = c.arm_com_fraction * l;
  const double inertia_pivot = c.arm_inertia_kgm2 + c.arm_mass_kg * lc * lc + c.hub_mass_kg * l * l;
  return inertia_pivot / (l * l);
}
double Rig::effective_vertical_weight_n() const {
  const RigConfig& c = impl_->cfg;
  return k::norm(impl_->gravity) * (c.hub_mass_kg + c.arm_com_fraction * c.arm_mass_kg);
}

namespace {
// The rig's fields but its joints (which Bullet holds: set through its setters).
template <class Archive, class Impl>
void rig_fields(Archive& ar, Impl& m) {
  ar.field("held", m.held); ar.field("hold_q_arm", m.hold_q_arm);
  ar.field("load_force_n", m.load_force_n); ar.field("load_torque_nm", m.load_torque_nm);
  ar.field("steps", m.steps); ar.field("hub", m.hub);
  ar.field("arm_com_m", m.arm_com_m); ar.field("accel_velocity_mps", m.accel_velocity_mps);
  ar.field("accel_vertical_mps2", m.accel_vertical_mps2); ar.field("motor_torque_nm", m.motor_torque_nm);
  ar.field("motor_work_j", m.motor_work_j); ar.field("load_work_j", m.load_work_j); ar.field("pin_work_j", m.pin_work_j);
}

// A compliant chassis's fields, after the rest (a rigid pivot's state is the
// one of before, so its old checkpoints load).
template <class Archive, class Impl>
void chassis_fields(Archive& ar, Impl& m) {
  ar.field("hold_q_chassis", m.hold_q_chassis);
  ar.field("chassis_damper_work_j", m.chassis_damper_work_j);
  ar.field("chassis_max_abs_m", m.chassis_max_abs_m);
}
}  // namespace

void Rig::save_state(state::Writer& w) const {
  const Impl& m = *impl_;
  const double joints[4] = {m.q_arm(), m.q_hub(), m.qd_arm(), m.qd_hub()};
  w.field("joints", joints);
  rig_fields(w, m);
  if (m.chassis) {
    const double chassis_joint[2] = {m.q_chassis(), m.qd_chassis()};
    w.field("chassis_joint", chassis_joint);
    chassis_fields(w, m);
  }
}

void Rig::load_state(state::Reader& r) {
  Impl& m = *impl_;
  double joints[4];
  r.field("joints", joints);
  m.body->setJointPos(m.arm_link, joints[0]);
  m.body->setJointPos(m.hub_link, joints[1]);
  m.body->setJointVel(m.arm_link, joints[2]);
  m.body->setJointVel(m.hub_link, joints[3]);
  rig_fields(r, m);
  if (m.chassis) {
    double chassis_joint[2];
    r.field("chassis_joint", chassis_joint);
    m.body->setJointPos(m.chassis_link, chassis_joint[0]);
    m.body->setJointVel(m.chassis_link, chassis_joint[1]);
    chassis_fields(r, m);
  }
}

double Rig::chassis_displacement_m() const { return impl_->q_chassis(); }
double Rig::chassis_max_abs_displacement_m() const { return impl_->chassis_max_abs_m; }
double Rig::time_s() const { return double(impl_->steps) * impl_->cfg.step_s; }
std::int64_t Rig::steps() const { return impl_->steps; }
const RigConfig& Rig::config() const { return impl_->cfg; }

}  // namespace pfw::rig
