#include "core/scene.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/input_error.hpp"
#include "common/units.hpp"
#include "core/splitmix64.hpp"
#include "pfw/kernels/integrator.hpp"

namespace pfw {

namespace {

k::Vec3 v3(const Vec3Array& a) { return {a[0], a[1], a[2]}; }

}  // namespace

Particles lattice_fill(const SceneConfig& cfg, const MaterialTable& mats) {
  const ParticlesConfig& pc = cfg.particles;
  const WallConfig* cyl = nullptr;
  for (const WallConfig& w : cfg.walls)
    if (w.kind == WallKind::cylinder) { cyl = &w; break; }
  if (!cyl)
    throw InputError(cfg.source_file, "particles.fill", "lattice", "a lattice fill needs a cylinder wall to fill");
  const double r = pc.radius_m;
  const double a = pc.lattice_spacing_m > 0.0 ? pc.lattice_spacing_m : 2.1 * r;
  if (a < 2.0 * (r + pc.lattice_jitter_m))
    throw InputError(cfg.source_file, "particles.lattice_spacing_m", std::to_string(a),
                     "must be at least 2 (radius_m + lattice_jitter_m) so that no two spheres overlap");
  const k::Vec3 u = (1.0 / k::norm(v3(cyl->axis))) * v3(cyl->axis);
  k::Vec3 e1 = std::fabs(u.x) < 0.9 ? k::Vec3{1, 0, 0} : k::Vec3{0, 1, 0};
  e1 = e1 - k::dot(e1, u) * u;
  e1 = (1.0 / k::norm(e1)) * e1;
  const k::Vec3 e2 = k::cross(u, e1);
  const k::Vec3 c0 = v3(cyl->point_m);
  const double margin = 0.001 * 2.0 * r / 0.0127;  // gen_case.py: 1 mm for d = 12.7 mm
  const double rmax = cyl->radius_m - r - margin - pc.lattice_jitter_m;
  const double half = cyl->length_m > 0.0 ? 0.5 * cyl->length_m - r - margin - pc.lattice_jitter_m : 0.0;
  const long nxy = static_cast<long>(rmax / a) + 1;
  const long nz = cyl->length_m > 0.0 ? static_cast<long>(2.0 * half / a) + 1 : 1;
  const double z0 = -static_cast<double>(nz - 1) * a / 2.0;
  const k::Vec3 g = v3(cfg.gravity_mps2);
  const k::Vec3 down = k::norm(g) > 0.0 ? (1.0 / k::norm(g)) * g : -1.0 * e2;
  struct Site { double height; long key; k::Vec3 x; };
  std::vector<Site> sites;
  for (long i = -nxy; i <= nxy; ++i)
    for (long j = -nxy; j <= nxy; ++j) {
      const double s1 = static_cast<double>(i) * a, s2 = static_cast<double>(j) * a;
      if (s1 * s1 + s2 * s2 > rmax * rmax) continue;
      for (long kz = 0; kz < nz; ++kz) {
        const k::Vec3 x = c0 + s1 * e1 + s2 * e2 + (z0 + static_cast<double>(kz) * a) * u;
        sites.push_back({-k::dot(x - c0, down), (i * 100003 + j) * 100003 + kz, x});
      }
    }
  std::sort(sites.begin(), sites.end(), [](const Site& p, const Site& q) {
    return p.height != q.height ? p.height < q.height : p.key < q.key;
  });
  if (static_cast<std::int64_t>(sites.size()) < pc.count)
    throw InputError(cfg.source_file, "particles.count", std::to_string(pc.count),
                     "the lattice inside wall '" + cyl->name + "' holds only " + std::to_string(sites.size()) +
                         " spheres at spacing " + std::to_string(a) + " m");
  const int species = mats.index_of(pc.material);
  const double density = mats.material(species).density_kg_per_m3;
  Particles p;
  const std::size_t n = static_cast<std::size_t>(pc.count);
  p.resize(n);
  SplitMix64 rng{cfg.time.seed};
  const double jit = pc.lattice_jitter_m;
  // Solid-body rotation with the cylinder's motion, if asked.
  const k::Vec3 ax = (1.0 / k::norm(v3(cyl->motion.axis))) * v3(cyl->motion.axis);
  const double omega = units::rpm_to_radps(cyl->motion.rpm);
  for (std::size_t i = 0; i < n; ++i) {
    k::Vec3 x = sites[i].x;
    if (jit > 0.0) x += k::Vec3{rng.uniform(-jit, jit), rng.uniform(-jit, jit), rng.uniform(-jit, jit)};
    p.id[i] = static_cast<std::int64_t>(i) + 1;
    p.species[i] = species;
    p.radius_m[i] = r;
    p.x_m[i] = x.x; p.y_m[i] = x.y; p.z_m[i] = x.z;
    set_sphere_mass(p, i, density);
    if (pc.initial_solid_body_rotation) {
      const k::Vec3 v = omega * k::cross(ax, x - v3(cyl->motion.axis_point_m));
      p.vx_mps[i] = v.x; p.vy_mps[i] = v.y; p.vz_mps[i] = v.z;
      p.wx_radps[i] = omega * ax.x; p.wy_radps[i] = omega * ax.y; p.wz_radps[i] = omega * ax.z;
    }
  }
  return p;
}

BuiltScene build_scene(const SceneConfig& cfg, const std::vector<TriangleMesh>& meshes,
                       const ParticleData* data) {
  MaterialTable mats(cfg.materials, cfg.contact);
  const int species = mats.index_of(cfg.particles.material);
  Particles parts;
  if (cfg.particles.fill == FillKind::lammps_data) {
    if (!data) throw std::invalid_argument("build_scene: lammps_data fill without data");
    const std::size_t n = data->size();
    parts.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      parts.id[i] = data->id[i];
      parts.species[i] = species;
      parts.radius_m[i] = data->radius_m[i];
      parts.x_m[i] = data->x_m[i]; parts.y_m[i] = data->y_m[i]; parts.z_m[i] = data->z_m[i];
      parts.vx_mps[i] = data->vx_mps[i]; parts.vy_mps[i] = data->vy_mps[i]; parts.vz_mps[i] = data->vz_mps[i];
      parts.wx_radps[i] = data->wx_radps[i]; parts.wy_radps[i] = data->wy_radps[i]; parts.wz_radps[i] = data->wz_radps[i];
      set_sphere_mass(parts, i, data->density_kg_per_m3[i]);
    }
  } else {
    parts = lattice_fill(cfg, mats);
  }
  double rmin = 1e300;
  for (double r : parts.radius_m) rmin = std::min(rmin, r);
  BuiltScene out;
  out.time_step = choose_time_step(cfg.time.step_s, cfg.time.rayleigh_fraction, mats.material(species),
                                   rmin, cfg.source_file);
  std::vector<std::string> names;
  for (const MaterialConfig& m : cfg.materials) names.push_back(m.name);
  SimulationParams sp;
  sp.step_s = out.time_step.step_s;
  sp.skin_m = cfg.neighbour.skin_m > 0.0 ? cfg.neighbour.skin_m : 0.25 * 2.0 * cfg.particles.radius_m;
  if (cfg.neighbour.skin_m <= 0.0 && cfg.particles.radius_m <= 0.0) sp.skin_m = 0.5 * rmin;
  sp.sort_every_builds = cfg.neighbour.sort_every_builds;
  sp.adaptive_skin = cfg.neighbour.adaptive_skin;
  sp.gravity_mps2 = v3(cfg.gravity_mps2);
  out.sim = std::make_unique<Simulation>(std::move(parts), make_walls(cfg, meshes, names), std::move(mats), sp);
  return out;
}

}  // namespace pfw
