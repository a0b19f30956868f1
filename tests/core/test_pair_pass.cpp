// The pair pass runs the contact law on batches of contacts, in a loop the
// compiler vectorises (src/core/pair_forces.cpp). Every way of running that
// loop must give the bits of one contact at a time: the same operations on
// the same operands, whatever the vector width. A lane that took another
// branch than its contact would, a contraction into a fused multiply-add or
// a reordered sum would show here as a different bit after a few hundred
// steps of a chaotic granular flow.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "core/test_scenes.hpp"

namespace pfw {
namespace {
using namespace pfw::testing;

constexpr int kSteps = 2000;

struct WidthRun {
  std::vector<double> state;
  std::vector<double> ledger;  // every field of the energy ledger
  std::int64_t contacts = 0;
  std::string isa;
};

// The spun drum (2,786 spheres at 131 rpm, 8 thrown inward) for 2,000 steps (0.1 s) at
// 2 threads; with rolling resistance on, the rolling path of the law runs too.
WidthRun spun_drum_run(ContactLawVectors vectors, bool rolling) {
  omp_set_num_threads(2);
  SceneSpec s = spun_drum();
  if (rolling) {
    s.mat = material(0.6, 0.4, 1e7, 0.3, 900.0, 0.05);
    s.contact.rolling = RollingModel::epsd;
  }
  s.vectors = vectors;
  auto sim = build(s);
  WidthRun out;
  for (int n = 0; n < kSteps; ++n) {
    sim->step();
    out.contacts += sim->sample().particle_contacts;
  }
  out.state = state_bits(sim->particles());
  const EnergyLedger e = sim->energy();
  static_assert(sizeof e % sizeof(double) == 0);
  out.ledger.resize(sizeof e / sizeof(double));
  std::memcpy(out.ledger.data(), &e, sizeof e);
  out.isa = sim->contact_law_isa();
  return out;
}

void expect_same_bits_at_every_width(bool rolling) {
  const WidthRun one = spun_drum_run(ContactLawVectors::scalar, rolling);
  const WidthRun base = spun_drum_run(ContactLawVectors::baseline, rolling);
  const WidthRun widest = spun_drum_run(ContactLawVectors::widest, rolling);
  EXPECT_EQ(one.isa, "scalar");
  EXPECT_EQ(base.isa, "baseline");
#if defined(__x86_64__) && defined(__GNUC__)
  EXPECT_EQ(widest.isa, __builtin_cpu_supports("avx2") ? "avx2" : "baseline");
#endif
  ::testing::Test::RecordProperty("widest_contact_law", widest.isa);
  std::printf("widest contact-law loop on this CPU: %s\n", widest.isa.c_str());
  // Enough contacts for the comparison to mean something: the bed is packed.
  std::printf("contacts per step: %g\n", static_cast<double>(one.contacts) / kSteps);
  // Measured: 2,205 contacts per step on average, some 4 million contact
  // evaluations compared per run.
  EXPECT_GT(one.contacts, 1000 * kSteps);
  EXPECT_TRUE(bitwise_equal(one.state, base.state));
  EXPECT_TRUE(bitwise_equal(one.state, widest.state));
  EXPECT_TRUE(bitwise_equal(one.ledger, base.ledger));
  EXPECT_TRUE(bitwise_equal(one.ledger, widest.ledger));
}

TEST(PairPass, EveryVectorWidthGivesTheSameBits) { expect_same_bits_at_every_width(false); }
TEST(PairPass, EveryVectorWidthGivesTheSameBitsWithRolling) { expect_same_bits_at_every_width(true); }

}  // namespace
}  // namespace pfw
