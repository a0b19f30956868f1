#pragma once
// Small scenes for the core tests, built from the config structs directly
// (no YAML), so each test states its physics in a few lines.
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "common/units.hpp"
#include "core/scene.hpp"
#include "core/simulation.hpp"
#include "pfw/kernels/integrator.hpp"

namespace pfw::testing {

inline MaterialConfig material(double restitution, double mu, double e_pa = 1e7, double nu = 0.3,
                               double rho = 900.0, double mu_r = 0.0) {
  MaterialConfig m;
  m.name = "m";
  m.density_kg_per_m3 = rho;
  m.youngs_modulus_pa = e_pa;
  m.poisson_ratio = nu;
  m.restitution = restitution;
  m.sliding_friction = mu;
  m.rolling_friction = mu_r;
  return m;
}

struct SphereInit {
  k::Vec3 x, v, w;
  double r = 0.00635;
};

inline Particles make_particles(const std::vector<SphereInit>& s, double rho) {
  Particles p;
  p.resize(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double r = s[i].r, m = rho * 4.0 / 3.0 * units::kPi * r * r * r;
    p.id[i] = static_cast<std::int64_t>(i) + 1;
    p.species[i] = 0;
    p.radius_m[i] = r;
    p.mass_kg[i] = m;
    p.inv_mass_per_kg[i] = 1.0 / m;
    p.inv_inertia_per_kg_m2[i] = 1.0 / k::solid_sphere_inertia(m, r);
    p.x_m[i] = s[i].x.x; p.y_m[i] = s[i].x.y; p.z_m[i] = s[i].x.z;
    p.vx_mps[i] = s[i].v.x; p.vy_mps[i] = s[i].v.y; p.vz_mps[i] = s[i].v.z;
    p.wx_radps[i] = s[i].w.x; p.wy_radps[i] = s[i].w.y; p.wz_radps[i] = s[i].w.z;
  }
  return p;
}

inline WallConfig plane_wall(k::Vec3 point, k::Vec3 normal) {
  WallConfig w;
  w.name = "plane";
  w.kind = WallKind::plane;
  w.material = "m";
  w.point_m = {point.x, point.y, point.z};
  w.normal = {normal.x, normal.y, normal.z};
  return w;
}

struct SceneSpec {
  std::vector<SphereInit> spheres;
  MaterialConfig mat = material(1.0, 0.0);
  ContactConfig contact;
  std::vector<WallConfig> walls;
  std::vector<TriangleMesh> meshes;
  k::Vec3 gravity;
  double dt_s = 0.0;        // 0: 0.15 T_R
  double skin_m = 0.003175;
  int sort_every_builds = 10;
  bool adaptive_skin = true;
  ContactLawVectors vectors = ContactLawVectors::widest;
  Periodic periodic;        // none by default
};

inline std::unique_ptr<Simulation> build(const SceneSpec& s) {
  SceneConfig cfg;
  cfg.materials = {s.mat};
  cfg.contact = s.contact;
  cfg.walls = s.walls;
  for (auto& w : cfg.walls) w.material = s.mat.name;
  std::vector<std::string> names{s.mat.name};
  SimulationParams sp;
  double rmin = 1e300;
  for (const auto& q : s.spheres) rmin = std::min(rmin, q.r);
  sp.step_s = s.dt_s > 0 ? s.dt_s : 0.15 * rayleigh_time_s(s.mat, rmin);
  sp.skin_m = s.skin_m;
  sp.sort_every_builds = s.sort_every_builds;
  sp.adaptive_skin = s.adaptive_skin;
  sp.contact_law_vectors = s.vectors;
  sp.gravity_mps2 = s.gravity;
  sp.periodic = s.periodic;
  return std::make_unique<Simulation>(make_particles(s.spheres, s.mat.density_kg_per_m3),
                                      make_walls(cfg, s.meshes, names), MaterialTable(cfg.materials, cfg.contact), sp);
}

// A closed drum of triangles (band and two end fans) about z, radius R,
// length L, as a driven wall at rest (the caller sets its pose each step).
inline Wall mesh_drum(double radius_m, double length_m, int around) {
  Wall w;
  w.name = "drum";
  w.kind = WallKind::mesh;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < around; ++i) {
      const double th = 2.0 * units::kPi * i / around;
      w.vertices0_m.push_back({radius_m * std::cos(th), radius_m * std::sin(th), (j - 0.5) * length_m});
    }
  w.vertices0_m.push_back({0, 0, -0.5 * length_m});
  w.vertices0_m.push_back({0, 0, 0.5 * length_m});
  const int lo = 2 * around, hi = lo + 1;
  for (int i = 0; i < around; ++i) {
    const int a = i, b = (i + 1) % around;
    w.triangles.push_back({a, a + around, b});
    w.triangles.push_back({b, a + around, b + around});
    w.triangles.push_back({lo, b, a});
    w.triangles.push_back({hi, a + around, b + around});
  }
  w.vertices_m = w.vertices0_m;
  w.vertex_velocities_mps.assign(w.vertices_m.size(), {});
  w.motion.driven = true;
  w.motion.axis = {0, 0, 1};
  return w;
}

inline double total_energy(const EnergyLedger& e) {
  return e.kinetic_total_j() + e.elastic_total_j() + e.potential_gravity_j + e.dissipated_total_j() -
         e.work_by_walls_j - e.work_by_stiffness_change_j;
}

// Index of the particle with a given id (the core re-sorts its storage).
inline std::size_t slot_of(const Particles& p, std::int64_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  return p.size();
}

// A centrifuged charge riding with its drum (radius 0.2 m, 131 rpm, Fr 3.8):
// 2,786 spheres on a loose lattice in the outer annulus, started in
// solid-body rotation, and eight of them thrown towards the axis at 3 m/s.
// Above the size at which the loops go parallel.
inline SceneSpec spun_drum() {
  const double big_r = 0.2, half_len = 0.05, r = 0.00635, pitch = 0.0128;
  const double omega = units::rpm_to_radps(131.0);
  SceneSpec s;
  s.mat = material(0.6, 0.4);
  s.gravity = {0, -9.81, 0};
  for (double x = -big_r; x < big_r; x += pitch)
    for (double y = -big_r; y < big_r; y += pitch)
      for (double z = -half_len + r + 1e-4; z < half_len - r; z += pitch) {
        const double rr = std::hypot(x, y);
        if (rr < 0.13 || rr > big_r - r - 1e-4) continue;
        s.spheres.push_back({{x, y, z}, {-omega * y, omega * x, 0}, {0, 0, omega}});
      }
  for (std::size_t i = 0; i < 8; ++i) {
    SphereInit& q = s.spheres[i * 330];
    const double rr = std::hypot(q.x.x, q.x.y);
    q.v = q.v - (3.0 / rr) * k::Vec3{q.x.x, q.x.y, 0};
  }
  WallConfig cyl;
  cyl.name = "drum"; cyl.kind = WallKind::cylinder;
  cyl.axis = {0, 0, 1}; cyl.radius_m = big_r; cyl.length_m = 2 * half_len; cyl.motion.rpm = 131;
  s.walls.push_back(cyl);
  for (double side : {-1.0, 1.0}) {
    WallConfig end;
    end.name = side < 0 ? "lo" : "hi";
    end.kind = WallKind::disc;
    end.point_m = {0, 0, half_len * side};
    end.normal = {0, 0, -side};
    end.disc_radius_m = big_r;
    end.motion.rpm = 131;
    s.walls.push_back(end);
  }
  s.dt_s = 5e-5;
  return s;
}

// Positions, velocities and spins in storage order, for bitwise comparisons.
inline std::vector<double> state_bits(const Particles& p) {
  std::vector<double> s;
  for (const auto* a : {&p.x_m, &p.y_m, &p.z_m, &p.vx_mps, &p.vy_mps, &p.vz_mps, &p.wx_radps, &p.wy_radps, &p.wz_radps})
    s.insert(s.end(), a->begin(), a->end());
  return s;
}

inline bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace pfw::testing
