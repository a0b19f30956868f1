// The wall contacts' pass (src/core/particle_pass.cpp and walls.cpp): the
// contact law runs on batches of wall contacts, in a loop the compiler
// vectorises, and the contact search leaves out a candidate triangle whose
// plane is beyond the sphere's radius before the closest-point search. Both
// claim to change no bit: every vector width must give the bits of one
// contact at a time, and the plane test must leave exactly the contacts that
// the closest-point search alone finds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "common/units.hpp"
#include "core/test_scenes.hpp"

namespace pfw::testing {
namespace {

constexpr int kSteps = 3000;

struct WallPassRun {
  std::vector<double> state;
  std::vector<double> ledger;       // every field of the energy ledger
  std::vector<double> node_forces;  // the deformable mesh's vertex forces, last step
  std::vector<double> loads;        // every wall's load, last step
  std::int64_t wall_contacts = 0;   // summed over the steps
};

// A charge of spheres (radius 6.35 mm) centrifuged in a deformable mesh drum
// (radius 0.08 m, 0.06 m long, 48 segments) whose vertices weigh 2 g each,
// turning at 200 rpm about z with gravity across, with a rigid plane just
// inside the drum's lower end: faces, seams, the drum's end fans, a light
// mesh (reduced masses) and a rigid wall, for 3,000 steps (0.15 s).
WallPassRun drum_bed_run(ContactLawVectors vectors, bool rolling) {
  const double big_r = 0.08, len = 0.06, r = 0.00635, pitch = 0.0131, omega = units::rpm_to_radps(200.0);
  const double floor_z = -0.5 * len + 0.001;
  SceneSpec s;
  s.mat = rolling ? material(0.6, 0.4, 1e7, 0.3, 900.0, 0.05) : material(0.6, 0.4);
  if (rolling) s.contact.rolling = RollingModel::epsd;
  s.gravity = {0, -9.81, 0};
  for (double x = -big_r; x < big_r; x += pitch)
    for (double y = -big_r; y < big_r; y += pitch)
      for (double z = floor_z + r + 5e-4; z < 0.5 * len - r; z += pitch) {
        const double rho = std::hypot(x, y);
        if (rho > 0.045 && rho < big_r - r - 5e-4) s.spheres.push_back({{x, y, z}, {-omega * y, omega * x, 0}, {0, 0, omega}});
      }
  s.walls = {plane_wall({0, 0, floor_z}, {0, 0, 1})};
  s.vectors = vectors;
  auto base = build(s);
  Wall drum = mesh_drum(big_r, len, 48);
  drum.deformable = true;
  drum.vertex_inverse_mass_per_kg.assign(drum.vertices0_m.size(), 1.0 / 0.002);
  std::vector<Wall> walls = base->walls();
  walls.push_back(drum);
  SimulationParams sp;
  sp.step_s = base->step_s();
  sp.skin_m = s.skin_m;
  sp.gravity_mps2 = s.gravity;
  sp.contact_law_vectors = vectors;
  Simulation sim(base->particles(), walls, MaterialTable({s.mat}, s.contact), sp);
  const std::size_t mesh = walls.size() - 1;
  const Wall& w0 = sim.walls()[mesh];
  std::vector<k::Vec3> x(w0.vertices0_m.size()), v(x.size());
  WallPassRun out;
  for (int n = 1; n <= kSteps; ++n) {
    const double th = omega * n * sp.step_s;
    RigidRotation rot = w0.motion;
    rot.set_pose({0, 0, 0}, th, {0, 0, 0}, omega);
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] = rot.place_point(w0.vertices0_m[i]);
      v[i] = rot.velocity_at(x[i]);
    }
    sim.set_wall_pose(mesh, {0, 0, 0}, th, {0, 0, 0}, omega);
    sim.set_mesh_nodes(mesh, x, v);
    sim.step();
    out.wall_contacts += sim.sample().wall_contacts;
  }
  out.state = state_bits(sim.particles());
  const EnergyLedger e = sim.energy();
  out.ledger.resize(sizeof e / sizeof(double));
  std::memcpy(out.ledger.data(), &e, sizeof e);
  for (const k::Vec3& f : sim.mesh_node_forces(mesh)) out.node_forces.insert(out.node_forces.end(), {f.x, f.y, f.z});
  for (const WallLoad& L : sim.wall_loads()) {
    out.loads.insert(out.loads.end(), L.force_n.begin(), L.force_n.end());
    out.loads.insert(out.loads.end(), L.torque_nm.begin(), L.torque_nm.end());
  }
  return out;
}

void expect_same_bits_at_every_width(bool rolling) {
  const WallPassRun one = drum_bed_run(ContactLawVectors::scalar, rolling);
  const WallPassRun base = drum_bed_run(ContactLawVectors::baseline, rolling);
  const WallPassRun widest = drum_bed_run(ContactLawVectors::widest, rolling);
  std::printf("spheres: %zu, wall contacts per step: %g\n", one.state.size() / 9,
              static_cast<double>(one.wall_contacts) / kSteps);
  // Enough wall contacts for the comparison to mean something, and batches
  // that fill and flush (64 contacts each): measured 82 per step without
  // rolling resistance, about 245,000 compared per run.
  EXPECT_GT(one.wall_contacts, 50 * kSteps);
  for (const WallPassRun* r : {&base, &widest}) {
    EXPECT_EQ(r->wall_contacts, one.wall_contacts);
    EXPECT_TRUE(bitwise_equal(one.state, r->state));
    EXPECT_TRUE(bitwise_equal(one.ledger, r->ledger));
    EXPECT_TRUE(bitwise_equal(one.node_forces, r->node_forces));
    EXPECT_TRUE(bitwise_equal(one.loads, r->loads));
  }
}

TEST(WallPass, EveryVectorWidthGivesTheSameBits) { expect_same_bits_at_every_width(false); }
TEST(WallPass, EveryVectorWidthGivesTheSameBitsWithRolling) { expect_same_bits_at_every_width(true); }

// The plane test against the closest-point search alone: 20,000 spheres
// about a dented mesh drum, a third of them placed so that a face's plane is
// exactly at their radius (where a margin too small would drop a contact
// that the search keeps), the rest at random within reach of the mesh. The
// contacts found with the planes and without them (no planes: the search
// alone) must be the same, bit for bit.
TEST(WallPass, PlaneTestKeepsEveryContactTheSearchFinds) {
  const double big_r = 0.08, len = 0.06, r = 0.00635;
  Wall drum = mesh_drum(big_r, len, 24);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (k::Vec3& p : drum.vertices_m) p += 0.004 * k::Vec3{u(rng), u(rng), u(rng)};  // dents: no two faces coplanar
  std::vector<Wall> walls{drum};
  walls[0].update_triangle_planes();
  const std::size_t n = 20000;
  std::vector<double> x(n), y(n), z(n), rad(n, r), half_skin(n, 0.0015);
  for (std::size_t i = 0; i < n; ++i) {
    k::Vec3 p;
    if (i % 3 == 0) {  // on a face's plane at distance r, over the face's centroid (either side)
      const auto& tri = drum.triangles[i / 3 % drum.triangles.size()];
      const k::Vec3 a = drum.vertices_m[static_cast<std::size_t>(tri[0])], b = drum.vertices_m[static_cast<std::size_t>(tri[1])],
                    c = drum.vertices_m[static_cast<std::size_t>(tri[2])];
      const k::Vec3 nrm = k::cross(b - a, c - a);
      p = (1.0 / 3.0) * (a + b + c) + ((i / 3) % 2 ? 1.0 : -1.0) * r / k::norm(nrm) * nrm;
    } else {
      const double th = units::kPi * u(rng), rho = big_r + 0.012 * u(rng), zz = 0.5 * len * 1.2 * u(rng);
      p = {rho * std::cos(th), rho * std::sin(th), zz};
    }
    x[i] = p.x; y[i] = p.y; z[i] = p.z;
  }
  MeshCandidates cand;
  build_mesh_candidates(walls, x.data(), y.data(), z.data(), rad.data(), half_skin.data(), n, cand);
  std::vector<Wall> no_planes = walls;
  no_planes[0].triangle_planes.clear();
  std::int64_t contacts = 0, candidates = cand.start[n];
  for (std::size_t i = 0; i < n; ++i) {
    WallHit with[8], without[8];
    const k::Vec3 p{x[i], y[i], z[i]};
    const int a = find_wall_contacts(walls, cand, i, p, r, with, 8);
    const int b = find_wall_contacts(no_planes, cand, i, p, r, without, 8);
    ASSERT_EQ(a, b) << "sphere " << i;
    for (int h = 0; h < a; ++h) {
      EXPECT_EQ(with[h].wall, without[h].wall);
      EXPECT_EQ(with[h].element, without[h].element);
      EXPECT_EQ(std::memcmp(&with[h].geom, &without[h].geom, sizeof(k::ContactGeom)), 0) << "sphere " << i;
    }
    contacts += a;
  }
  std::printf("candidates: %lld, contacts: %lld\n", static_cast<long long>(candidates), static_cast<long long>(contacts));
  // The scene has contacts of every kind and far more candidates than
  // contacts, so the test has something to leave out and something to keep.
  EXPECT_GT(contacts, 5000);
  EXPECT_GT(candidates, 3 * contacts);
}

}  // namespace
}  // namespace pfw::testing
