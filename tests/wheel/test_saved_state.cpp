// A drop test given a saved state goes on bit for bit as the run that saved
// it (RollingDrop::save_state / load_state): the mechanism of the saved
// spun-up state, the checkpoints and the sweeps' resumable points. The
// reduced wheel (configs/rdt/small.yaml at a small fill, a short hold and a
// short drop) is saved once in the hold and once after impact, so that the
// restored pieces include the release, the pad's contact histories, the
// carcass's net, the rig's joints, the pair list with its histories and the
// sensors' filters. "The same" is exact: every sensor sample and every
// particle's state compared with ==.
#include <gtest/gtest.h>

#include <cstring>

#include "io/config_load.hpp"
#include "wheel/rolling_drop.hpp"

namespace pfw::wheel {
namespace {

WheelRunConfig short_drop(const std::string& link_law = "step_limited") {
  return io::load_wheel_config(PFW_SOURCE_DIR "/configs/rdt/small.yaml",
                               {"fill.fill_pct=30", "wheel_test.spin_min_s=0.05", "wheel_test.spin_max_s=0.1",
                                "wheel_test.drop_height_m=0.01", "wheel_test.after_impact_s=0.06",
                                "carcass.link_law=" + link_law});
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same(const RollingDrop& a, const RollingDrop& b) {
  ASSERT_EQ(a.sim().steps_done(), b.sim().steps_done());
  ASSERT_EQ(a.samples().size(), b.samples().size());
  for (std::size_t i = 0; i < a.samples().size(); ++i) {
    const SensorSample &x = a.samples()[i], &y = b.samples()[i];
    ASSERT_TRUE(same_bits(x.accel_record_mps2, y.accel_record_mps2)) << "sample " << i;
    ASSERT_TRUE(same_bits(x.pad_force_n, y.pad_force_n)) << "sample " << i;
    ASSERT_TRUE(same_bits(x.wheel_angle_rad, y.wheel_angle_rad)) << "sample " << i;
    ASSERT_EQ(x.phase, y.phase);
  }
  const Particles &p = a.sim().particles(), &q = b.sim().particles();
  ASSERT_EQ(p.id, q.id);  // the same slot order (re-sorted at the same builds)
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(same_bits(p.x_m[i], q.x_m[i]) && same_bits(p.y_m[i], q.y_m[i]) && same_bits(p.vz_mps[i], q.vz_mps[i]) &&
                same_bits(p.wx_radps[i], q.wx_radps[i]))
        << "particle " << p.id[i];
  }
  for (std::size_t n = 0; n < a.carcass().positions().size(); ++n)
    ASSERT_TRUE(same_bits(a.carcass().positions()[n].y, b.carcass().positions()[n].y)) << "node " << n;
  EXPECT_TRUE(same_bits(a.energy().balance_j(), b.energy().balance_j()));
  EXPECT_TRUE(same_bits(a.rig().hub().centre_m.y, b.rig().hub().centre_m.y));
  EXPECT_EQ(a.sim().neighbour_builds(), b.sim().neighbour_builds());
}

void saved_and_resumed(const std::string& link_law) {
  const WheelRunConfig cfg = short_drop(link_law);
  RollingDrop whole(cfg);
  std::string in_hold, after_impact;
  std::int64_t hold_step = 0, impact_step = 0;
  while (!whole.done()) {
    whole.step();
    if (in_hold.empty() && whole.time_s() >= 0.03) {
      state::Writer w;
      whole.save_state(w);
      in_hold = w.bytes();
      hold_step = whole.sim().steps_done();
    }
    if (after_impact.empty() && whole.phase() == DropPhase::contact &&
        whole.time_s() > whole.impact_time_s() + 0.01) {
      state::Writer w;
      whole.save_state(w);
      after_impact = w.bytes();
      impact_step = whole.sim().steps_done();
    }
  }
  ASSERT_FALSE(in_hold.empty());
  ASSERT_FALSE(after_impact.empty()) << "the short drop never touched the pad";
  ASSERT_GT(whole.release_time_s(), 0.03);  // the hold's save precedes the release

  for (const auto& [bytes, step] : {std::pair{in_hold, hold_step}, std::pair{after_impact, impact_step}}) {
    RollingDrop resumed(cfg);
    state::Reader r(bytes, "test");
    resumed.load_state(r);
    EXPECT_TRUE(r.at_end());
    ASSERT_EQ(resumed.sim().steps_done(), step);
    while (!resumed.done()) resumed.step();
    expect_same(whole, resumed);
    EXPECT_EQ(resumed.release_time_s(), whole.release_time_s());
    EXPECT_EQ(resumed.impact_time_s(), whole.impact_time_s());
  }
}

TEST(SavedState, ADropGoesOnBitForBitFromAStateSavedInTheHoldAndAfterImpact) { saved_and_resumed("step_limited"); }

// The compliant links' solve carries the nodes' positions at the step's start.
TEST(SavedState, TheSameWithTheRingGeometryLinks) { saved_and_resumed("ring_geometry"); }

// The trunk of an ensemble (RollingDrop::hold_to): a drop released from the
// spun-up state held on to its release time is the drop that release_after
// gives from the spun-up state, bit for bit, whether the trunk is held in one
// piece or in two with a save and restore between (as the ensemble does, one
// piece per drop).
TEST(SavedState, AnEnsemblesTrunkGivesTheDropOfTheDelayedRelease) {
  const WheelRunConfig cfg = short_drop("ring_geometry");
  RollingDrop spin(cfg);
  spin.hold_until_ready();
  while (!spin.ready_to_release()) spin.step();
  state::Writer w0;
  spin.save_state(w0);
  const std::string spun = w0.bytes();
  const double t0 = spin.time_s(), delay_s = 0.0123;  // not a whole number of steps: the rounding as release_after's

  RollingDrop direct(cfg);
  state::Reader r0(spun, "spun");
  direct.load_state(r0);
  direct.release_after(delay_s);
  while (!direct.done()) direct.step();
  ASSERT_GT(direct.release_time_s(), t0);

  for (const int pieces : {1, 2}) {
    std::string state = spun;
    for (int i = 1; i <= pieces; ++i) {
      RollingDrop held(cfg);
      state::Reader r(state, "trunk");
      held.load_state(r);
      ASSERT_TRUE(held.hold_to(t0 + delay_s * i / pieces));
      state::Writer w;
      held.save_state(w);
      state = w.bytes();
    }
    RollingDrop trunk(cfg);
    state::Reader r(state, "trunk");
    trunk.load_state(r);
    trunk.release_after(0.0);
    while (!trunk.done()) trunk.step();
    EXPECT_EQ(trunk.release_time_s(), direct.release_time_s()) << pieces << " piece(s)";
    expect_same(direct, trunk);
  }
  // A stop asked for holds short of the target and says so.
  RollingDrop stopped(cfg);
  state::Reader r1(spun, "spun");
  stopped.load_state(r1);
  EXPECT_FALSE(stopped.hold_to(t0 + delay_s, [] { return true; }));
  EXPECT_EQ(stopped.time_s(), t0);
}

// A state saved from another wheel (here: another fill) is refused with a
// message, not loaded into arrays of the wrong size.
TEST(SavedState, AStateOfAnotherWheelIsRefused) {
  RollingDrop a(short_drop());
  state::Writer w;
  a.save_state(w);
  WheelRunConfig other = io::load_wheel_config(PFW_SOURCE_DIR "/configs/rdt/small.yaml",
                                               {"fill.fill_pct=20"});
  RollingDrop b(other);
  state::Reader r(w.bytes(), "saved.state");
  try {
    b.load_state(r);
    FAIL() << "loaded a state of another fill";
  } catch (const state::MismatchError& e) {
    EXPECT_NE(std::string(e.what()).find("particles"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pfw::wheel
