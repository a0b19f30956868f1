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

const WallConfig* first_cylinder(const SceneConfig& cfg) {
  for (const WallConfig& w : cfg.walls)
    if (w.kind == WallKind::cylinder) return &w;
  return nullptr;
}

void give_solid_body_rotation(Particles& p, const WallMotionConfig& motion) {
  const k::Vec3 ax = (1.0 / k::norm(v3(motion.axis))) * v3(motion.axis);
  const double omega = units::rpm_to_radps(motion.rpm);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const k::Vec3 v = omega * k::cross(ax, k::Vec3{p.x_m[i], p.y_m[i], p.z_m[i]} - v3(motion.axis_point_m));
    p.vx_mps[i] = v.x; p.vy_mps[i] = v.y; p.vz_mps[i] = v.z;
    p.wx_radps[i] = omega * ax.x; p.wy_radps[i] = omega * ax.y; p.wz_radps[i] = omega * ax.z;
  }
}

Periodic periodic_of(const SceneConfig& cfg) {
  Periodic p;
  p.axis = cfg.periodic.index();
  p.min_m = cfg.periodic.min_m;
  p.length_m = cfg.periodic.max_m - cfg.periodic.min_m;
  return p;
}

Particles lattice_fill(const SceneConfig& cfg, const MaterialTable& mats) {
  const ParticlesConfig& pc = cfg.particles;
  const WallConfig* cyl = first_cylinder(cfg);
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
  long nz = cyl->length_m > 0.0 ? static_cast<long>(2.0 * half / a) + 1 : 1;
  double z0 = -static_cast<double>(nz - 1) * a / 2.0, az = a;
  // Periodic along the cylinder's axis (the loader allows no other): layers
  // spread evenly over the period, at least a apart across its faces too.
  const Periodic per = periodic_of(cfg);
  if (per.on()) {
    nz = std::max(1L, static_cast<long>(per.length_m / a));
    const double c0_a = cyl->point_m[static_cast<std::size_t>(per.axis)];
    const double u_a = per.axis == 0 ? u.x : per.axis == 1 ? u.y : u.z;  // +-1
    az = per.length_m / static_cast<double>(nz) / u_a;
    z0 = (per.min_m - c0_a) / u_a + 0.5 * az;
  }
  // Cylinders facing outward (an inner rim): no site within reach of them.
  struct Core { k::Vec3 point, axis; double min_rho; };
  std::vector<Core> cores;
  for (const WallConfig& w : cfg.walls)
    if (w.kind == WallKind::cylinder && w.facing == CylinderFacing::outward)
      cores.push_back({v3(w.point_m), (1.0 / k::norm(v3(w.axis))) * v3(w.axis), w.radius_m + r + margin + pc.lattice_jitter_m});
  const auto clear_of_cores = [&](k::Vec3 x) {
    for (const Core& c : cores) {
      k::Vec3 radial;
      k::cylinder_radial(x, c.point, c.axis, 0.0, radial);
      if (k::norm(radial) < c.min_rho) return false;
    }
    return true;
  };
  const k::Vec3 g = v3(cfg.gravity_mps2);
  const k::Vec3 down = k::norm(g) > 0.0 ? (1.0 / k::norm(g)) * g : -1.0 * e2;
  struct Site { double height; long key; k::Vec3 x; };
  std::vector<Site> sites;
  for (long i = -nxy; i <= nxy; ++i)
    for (long j = -nxy; j <= nxy; ++j) {
      const double s1 = static_cast<double>(i) * a, s2 = static_cast<double>(j) * a;
      if (s1 * s1 + s2 * s2 > rmax * rmax) continue;
      for (long kz = 0; kz < nz; ++kz) {
        const k::Vec3 x = c0 + s1 * e1 + s2 * e2 + (z0 + static_cast<double>(kz) * az) * u;
        if (!clear_of_cores(x)) continue;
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
  for (std::size_t i = 0; i < n; ++i) {
    k::Vec3 x = sites[i].x;
    if (jit > 0.0) x += k::Vec3{rng.uniform(-jit, jit), rng.uniform(-jit, jit), rng.uniform(-jit, jit)};
    p.id[i] = static_cast<std::int64_t>(i) + 1;
    p.species[i] = species;
    p.radius_m[i] = r;
    p.x_m[i] = x.x; p.y_m[i] = x.y; p.z_m[i] = x.z;
    set_sphere_mass(p, i, density);
  }
  // Solid-body rotation with the cylinder's motion, if asked and if it turns
  // from the start (a later start gives it then: run/scene_run.cpp).
  if (pc.initial_solid_body_rotation && cyl->motion.start_s == 0.0) give_solid_body_rotation(p, cyl->motion);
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
  double rmin = 1e300, rmax = 0.0;
  for (double r : parts.radius_m) { rmin = std::min(rmin, r); rmax = std::max(rmax, r); }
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
  sp.periodic = periodic_of(cfg);
  if (sp.periodic.on()) {
    const double cell_m = 2.0 * rmax + sp.skin_m;
    if (sp.periodic.length_m < 3.0 * cell_m)
      throw InputError(cfg.source_file, "periodic.max_m", std::to_string(cfg.periodic.max_m),
                       "the period max_m - min_m = " + std::to_string(sp.periodic.length_m) +
                           " m must hold 3 neighbour cells of 2 radius + skin: at least " +
                           std::to_string(3.0 * cell_m) + " m");
  }
  out.sim = std::make_unique<Simulation>(std::move(parts), make_walls(cfg, meshes, names), std::move(mats), sp);
  return out;
}

}  // namespace pfw
