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

constexpr int kArm = 0, kHub = 1;  // Bullet link indices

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
struct Rig::Impl {
  RigConfig cfg;
  k::Vec3 gravity;
  k::Vec3 r0;             // pivot to hub at the start
  double length_m = 0, angle0_rad = 0;
  double omega_set_radps = 0;

  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::unique_ptr<btMultiBody> body;

  bool held = true;
  double hold_q_arm = 0;  // arm joint angle the pin holds
  k::Vec3 load_force_n;
  double load_torque_nm = 0;
  std::int64_t steps = 0;

  // State after the last step (read from Bullet) and what the step produced.
  HubState hub;
  k::Vec3 arm_com_m, arm_com0_m, accel_velocity_mps;
  double accel_vertical_mps2 = 0;
  double motor_torque_nm = 0;
  double motor_work_j = 0, load_work_j = 0, pin_work_j = 0;

  Impl(const RigConfig& c, k::Vec3 g) : cfg(c), gravity(g) {
    r0 = cfg.hub_start_m - cfg.pivot_m;
    length_m = k::norm(r0);
    angle0_rad = std::atan2(r0.y, r0.x);
    omega_set_radps = units::rpm_to_radps(cfg.rpm);

    // Fixed base at the pivot (its mass is never used); link 0 the arm, its
    // frame at its centre of mass; link 1 the hub, its centre on the bearing.
    // Both joints revolute about z; joint angles 0 at the start pose.
    const double f = cfg.arm_com_fraction;
    body = std::make_unique<btMultiBody>(2, btScalar(1), btVector3(1, 1, 1), true, false);
    body->setBasePos(bt(cfg.pivot_m));
    body->setWorldToBaseRot(btQuaternion::getIdentity());
    const btVector3 z(0, 0, 1);
    const double ia = cfg.arm_inertia_kgm2, ih = cfg.hub_inertia_kgm2;
    // Only the z inertias act (the motion is planar, every angular velocity
    // along z); the others are set to keep the tensors physical.
    body->setupRevolute(kArm, cfg.arm_mass_kg, btVector3(ia, ia, ia), -1, btQuaternion::getIdentity(), z,
                        btVector3(0, 0, 0), bt(f * r0), true);
    body->setupRevolute(kHub, cfg.hub_mass_kg, btVector3(0.5 * ih, 0.5 * ih, ih), kArm,
                        btQuaternion::getIdentity(), z, bt((1.0 - f) * r0), btVector3(0, 0, 0), true);
    body->finalizeMultiDof();
    // Bullet's defaults damp every multibody (0.04) and clamp coordinate
    // rates at 100 rad/s: the rig has neither.
    body->setLinearDamping(0);
    body->setAngularDamping(0);
    body->setMaxCoordinateVelocity(std::numeric_limits<btScalar>::max());
    body->setHasSelfCollision(false);
    body->setJointVel(kHub, omega_set_radps);  // the arm is at rest: lab rate = joint rate
    world.setGravity(bt(gravity));
    world.addMultiBody(body.get());
    pin();  // held from the start; the pose then comes from the same path every held step gives it
    read_state();
    arm_com0_m = arm_com_m;
  }
  ~Impl() { world.removeMultiBody(body.get()); }

  double q_arm() const { return body->getJointPos(kArm); }
  double q_hub() const { return body->getJointPos(kHub); }  // relative to the arm
  double qd_arm() const { return body->getJointVel(kArm); }
  double qd_hub() const { return body->getJointVel(kHub); }
  // Arm-frame offsets (from the arm's centre of mass) of points on the pivot-hub line.
  btVector3 on_arm(double fraction_of_length) const { return bt((fraction_of_length - cfg.arm_com_fraction) * r0); }
  // Velocity of a point of the arm (rotation about the fixed pivot).
  k::Vec3 arm_point_velocity(k::Vec3 p) const { return k::cross(k::Vec3{0, 0, qd_arm()}, p - cfg.pivot_m); }

  void read_state() {
    // The bearing as a point of the arm: the same place as the hub link's
    // origin, without the round trip through the hub's spin angle.
    hub.centre_m = vec(body->localPosToWorld(kArm, on_arm(1.0)));
    hub.velocity_mps = arm_point_velocity(hub.centre_m);
    hub.angle_rad = q_arm() + q_hub();
    hub.angular_velocity_radps = qd_arm() + qd_hub();
    arm_com_m = vec(body->localPosToWorld(kArm, btVector3(0, 0, 0)));
    accel_velocity_mps = arm_point_velocity(accelerometer_position());
  }
  k::Vec3 accelerometer_position() const { return vec(body->localPosToWorld(kArm, on_arm(cfg.accelerometer_fraction))); }

  double kinetic_j() const {
    const k::Vec3 va = arm_point_velocity(arm_com_m);
    return 0.5 * (cfg.arm_mass_kg * k::norm2(va) + cfg.arm_inertia_kgm2 * qd_arm() * qd_arm() +
                  cfg.hub_mass_kg * k::norm2(hub.velocity_mps) +
                  cfg.hub_inertia_kgm2 * hub.angular_velocity_radps * hub.angular_velocity_radps);
  }
  double potential_j() const {
    return -(cfg.arm_mass_kg * k::dot(gravity, arm_com_m - arm_com0_m) +
             cfg.hub_mass_kg * k::dot(gravity, hub.centre_m - cfg.hub_start_m));
  }

  // The pin: after Bullet's step the arm is put back at the held angle at
  // rest, exactly; the hub keeps its lab angle and rate (its bearing is free
  // of the arm's motion), so the motor sees the same hub as if the arm had
  // never moved. A Bullet joint-limit or motor constraint would hold it only
  // to its solver's tolerance.
  void pin() {
    const double th = q_arm() + q_hub(), w = qd_arm() + qd_hub();
    body->setJointPos(kArm, hold_q_arm);
    body->setJointVel(kArm, 0);
    body->setJointPos(kHub, th - hold_q_arm);
    body->setJointVel(kHub, w);
  }

  void step() {
    const double dt = cfg.step_s;
    // The motor: a velocity servo on the hub's lab rate, the stiffest stable
    // one (dead-beat: gain I_hub / dt), torque-limited. Causal: it acts on the
    // measured rate only, so a load torque T leaves a steady error T dt / I_hub
    // (1e-3 rad/s for 25 N m at 5 us).
    motor_torque_nm = std::clamp(cfg.hub_inertia_kgm2 * (omega_set_radps - hub.angular_velocity_radps) / dt,
                                 -cfg.motor_max_torque_nm, cfg.motor_max_torque_nm);
    body->addLinkForce(kHub, bt(load_force_n));
    body->addLinkTorque(kHub, btVector3(0, 0, load_torque_nm));
    body->addJointTorque(kHub, motor_torque_nm);  // +T on the hub, -T on the arm

    const HubState before = hub;
    const k::Vec3 accel_velocity_before = accel_velocity_mps;
    const double q_hub_before = q_hub();
    world.stepSimulation(dt, 0);  // maxSubSteps 0: exactly one step of dt
    if (held) pin();
    ++steps;
    read_state();

    hub.acceleration_mps2 = (1.0 / dt) * (hub.velocity_mps - before.velocity_mps);
    accel_vertical_mps2 = (accel_velocity_mps.y - accel_velocity_before.y) / dt;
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
  if (held && !m.held) {  // caught where it is: the arm's swing energy goes to the pin
    const double kinetic_before_j = m.kinetic_j();
    m.hold_q_arm = m.q_arm();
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
  return {m.kinetic_j(), m.potential_j(), m.motor_work_j, m.load_work_j, m.pin_work_j};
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
}  // namespace

void Rig::save_state(state::Writer& w) const {
  const Impl& m = *impl_;
  const double joints[4] = {m.q_arm(), m.q_hub(), m.qd_arm(), m.qd_hub()};
  w.field("joints", joints);
  rig_fields(w, m);
}

void Rig::load_state(state::Reader& r) {
  Impl& m = *impl_;
  double joints[4];
  r.field("joints", joints);
  m.body->setJointPos(kArm, joints[0]);
  m.body->setJointPos(kHub, joints[1]);
  m.body->setJointVel(kArm, joints[2]);
  m.body->setJointVel(kHub, joints[3]);
  rig_fields(r, m);
}

double Rig::time_s() const { return double(impl_->steps) * impl_->cfg.step_s; }
std::int64_t Rig::steps() const { return impl_->steps; }
const RigConfig& Rig::config() const { return impl_->cfg; }

}  // namespace pfw::rig
