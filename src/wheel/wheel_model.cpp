#include "wheel/wheel_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "common/format.hpp"
#include "common/input_error.hpp"
#include "common/units.hpp"
#include "core/splitmix64.hpp"
#include "wheel/fill_packing.hpp"

namespace pfw::wheel {

namespace {

int material_index(const WheelRunConfig& cfg, const MaterialTable& mats, const std::string& key,
                   const std::string& name) {
  try {
    return mats.index_of(name);
  } catch (const std::out_of_range&) {
    std::string known;
    for (const MaterialConfig& m : cfg.materials) known += (known.empty() ? "" : ", ") + m.name;
    throw InputError(cfg.source_file, key, name, "no material of that name (defined: " + known + ")");
  }
}

// The rim: a cylindrical band of triangles from bead to bead, in the
// reference pose, as a mesh wall driven by the hub.
Wall rim_wall(double radius_m, double half_width_m, int around, int material) {
  Wall w;
  w.name = "rim";
  w.kind = WallKind::mesh;
  w.material = material;
  const int along = std::max(1, static_cast<int>(std::ceil(2.0 * half_width_m / (units::kTwoPi * radius_m / around))));
  for (int j = 0; j <= along; ++j)
    for (int i = 0; i < around; ++i) {
      const double th = units::kTwoPi * i / around;
      w.vertices0_m.push_back({radius_m * std::cos(th), radius_m * std::sin(th),
                               -half_width_m + 2.0 * half_width_m * j / along});
    }
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      const int a = j * around + i, b = j * around + (i + 1) % around;
      w.triangles.push_back({a, a + around, b});
      w.triangles.push_back({b, a + around, b + around});
    }
  w.vertices_m = w.vertices0_m;
  return w;
}

Wall carcass_wall(const CarcassMesh& mesh, bool deformable, int material) {
  Wall w;
  w.name = "carcass";
  w.kind = WallKind::mesh;
  w.material = material;
  w.deformable = deformable;
  w.vertices0_m = mesh.nodes_m;
  for (const auto& t : mesh.triangles)
    w.triangles.push_back({static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])});
  w.vertices_m = w.vertices0_m;
  w.vertex_velocities_mps.assign(w.vertices_m.size(), {});
  return w;
}

void drive(Wall& w, const RimPose& pose) {
  w.motion.driven = true;
  w.motion.axis = {0, 0, 1};
  w.motion.axis_point0_m = {0, 0, 0};
  w.motion.set_pose(pose.centre_m, pose.angle_rad, pose.velocity_mps, pose.omega_radps);
}

// Whether (rho, z) lies inside the closed polygon of one meridian: the
// carcass nodes from bead to bead, closed along the rim line.
bool inside_meridian(double rho, double z, const std::vector<std::pair<double, double>>& poly) {
  bool in = false;
  const std::size_t n = poly.size();
  for (std::size_t a = 0, b = n - 1; a < n; b = a++) {
    const auto [ra, za] = poly[a];
    const auto [rb, zb] = poly[b];
    if ((za > z) != (zb > z) && rho < ra + (z - za) * (rb - ra) / (zb - za)) in = !in;
  }
  return in;
}

// The fill lattice: the sites of a face-centred cubic lattice (nearest
// neighbours 2.08 r apart, so the +-2 % jitter never makes two spheres touch)
// inside the closed meridian section by at least r + 2 % of r, lowest first
// along gravity at the start pose (the wheel filled at rest), in the
// reference frame.
std::vector<k::Vec3> lattice_sites(const CarcassMesh& mesh, double rim_r, double b, double r, double jit,
                                   const Vec3Array& gravity_mps2, const RimPose& start) {
  const double nn = 2.0 * r * 1.04;
  const double a = nn * std::sqrt(2.0);  // FCC cube edge
  const double margin = r + 0.02 * r + jit;
  const double rc = mesh.arc_centre_radius_m, rho_arc = mesh.arc_radius_m;
  const double rmax = rc + rho_arc;
  const auto inside = [&](k::Vec3 p) {
    const double rho = std::hypot(p.x, p.y);
    if (rho < rim_r + margin) return false;
    if (std::fabs(p.z) > b + rho_arc) return false;
    return std::hypot(rho - rc, p.z) < rho_arc - margin;
  };
  const k::Vec3 g{gravity_mps2[0], gravity_mps2[1], gravity_mps2[2]};
  const k::Vec3 down = k::norm(g) > 0.0 ? (1.0 / k::norm(g)) * g : k::Vec3{0, -1, 0};
  struct Site { double height; long key; k::Vec3 x0; };
  std::vector<Site> sites;
  const long nc = static_cast<long>(std::ceil(rmax / a)) + 1;
  const k::Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (long i = -nc; i <= nc; ++i)
    for (long j = -nc; j <= nc; ++j)
      for (long kz = -nc; kz <= nc; ++kz)
        for (int q = 0; q < 4; ++q) {
          const k::Vec3 x0{a * (static_cast<double>(i) + basis[q].x), a * (static_cast<double>(j) + basis[q].y),
                           a * (static_cast<double>(kz) + basis[q].z)};
          if (!inside(x0)) continue;
          const k::Vec3 x = start.place(x0);
          sites.push_back({-k::dot(x - start.centre_m, down), ((i * 1009 + j) * 1009 + kz) * 4 + q, x0});
        }
  std::sort(sites.begin(), sites.end(), [](const Site& p, const Site& q) {
    return p.height != q.height ? p.height < q.height : p.key < q.key;
  });
  std::vector<k::Vec3> out;
  out.reserve(sites.size());
  for (const Site& s : sites) out.push_back(s.x0);
  return out;
}
}  // namespace

CarcassGeometry carcass_geometry(const WheelRunConfig& cfg) {
  CarcassGeometry g;
  g.outer_radius_m = cfg.carcass.outer_radius_m;
  g.rim_radius_m = cfg.rim.radius_m;
  g.bead_half_width_m = cfg.carcass.bead_half_width_m;
  g.segments_around = cfg.carcass.segments_around;
  g.segments_meridian = cfg.carcass.segments_meridian;
  g.shear_lock_angle_deg = cfg.carcass.shear_lock_angle_deg;
  g.out_of_round_order = cfg.carcass.out_of_round_order;
  g.out_of_round_amplitude_m = cfg.carcass.out_of_round_amplitude_m;
  return g;
}

double fill_sphere_radius_m(const FillConfig& f) {
  return f.sphere_radius_m * std::cbrt(static_cast<double>(kThesisFullCount) / static_cast<double>(f.max_count));
}

WheelModel build_wheel(const WheelRunConfig& cfg, const RimPose& start) {
  WheelModel out;
  MaterialTable mats(cfg.materials, cfg.contact);
  const int sphere_mat = material_index(cfg, mats, "fill.material", cfg.fill.material);
  const int carcass_mat = material_index(cfg, mats, "carcass.material", cfg.carcass.material);
  const int rim_mat = material_index(cfg, mats, "rim.material", cfg.rim.material);
  const int pad_mat = material_index(cfg, mats, "pad.material", cfg.pad.material);
  try {
    out.mesh = make_carcass_mesh(carcass_geometry(cfg));
  } catch (const std::invalid_argument& e) {
    throw InputError(cfg.source_file, "carcass.outer_radius_m", format_number(cfg.carcass.outer_radius_m), e.what());
  }
  const CarcassMesh& mesh = out.mesh;

  // Time step: the Rayleigh choice (or the set step, checked), rounded down
  // to a whole number of steps per sensor sample.
  const double r = fill_sphere_radius_m(cfg.fill);
  out.sphere_radius_m = r;
  TimeStepChoice ts = choose_time_step(cfg.time.step_s, cfg.time.rayleigh_fraction, mats.material(sphere_mat), r,
                                       cfg.source_file);
  // One step for spheres, carcass and rig (carcass.hpp): the carcass's
  // contacts with the pad and the rim may need a shorter one.
  const double carcass_limit = Carcass::step_limit_s(mesh, cfg.carcass, mats, carcass_mat, pad_mat, rim_mat);
  if (carcass_limit < ts.step_s) {
    if (cfg.time.step_s > 0.0)
      throw InputError(cfg.source_file, "time.step_s", format_number(cfg.time.step_s),
                       "above the carcass's stable step " + format_number(carcass_limit) +
                           " s (its nodes' contact with the pad or the rim; soften those materials or set a smaller step)");
    ts.step_s = carcass_limit;
    ts.explanation += "; limited by the carcass's pad and rim contacts to " + format_number(carcass_limit) + " s";
  }
  const double sample_s = 1.0 / cfg.drop.sample_rate_hz;
  out.steps_per_sample = std::max(1, static_cast<int>(std::ceil(sample_s / ts.step_s - 1e-9)));
  ts.step_s = sample_s / out.steps_per_sample;
  ts.fraction = ts.step_s / ts.rayleigh_time_s;
  ts.explanation += "; rounded to " + std::to_string(out.steps_per_sample) + " steps per " +
                    format_number(cfg.drop.sample_rate_hz) + " Hz sample: " + format_number(ts.step_s) + " s";
  out.time_step = ts;

  const auto n = static_cast<std::int64_t>(std::llround(cfg.fill.fill_pct / 100.0 * static_cast<double>(cfg.fill.max_count)));
  if (n < 1)
    throw InputError(cfg.source_file, "fill.fill_pct", format_number(cfg.fill.fill_pct),
                     "gives no sphere at max_count " + std::to_string(cfg.fill.max_count));
  const double jit = cfg.fill.placement == FillPlacement::lattice ? cfg.fill.lattice_jitter_fraction * r : 0.0;
  const double rim_r = cfg.rim.radius_m, b = cfg.carcass.bead_half_width_m;
  const k::Vec3 g{cfg.gravity_mps2[0], cfg.gravity_mps2[1], cfg.gravity_mps2[2]};
  std::vector<k::Vec3> sites;  // the first n are filled
  if (cfg.fill.placement == FillPlacement::lattice) {
    sites = lattice_sites(mesh, rim_r, b, r, jit, cfg.gravity_mps2, start);
    out.fill_sites = static_cast<std::int64_t>(sites.size());
    if (n > out.fill_sites)
      throw InputError(cfg.source_file, "fill.fill_pct", format_number(cfg.fill.fill_pct),
                       "asks for " + std::to_string(n) + " spheres of radius " + format_number(r) +
                           " m; the carcass holds only " + std::to_string(out.fill_sites) +
                           " on the fill lattice without overlap at the start (lower fill_pct or max_count, or set "
                           "fill.placement random)");
  } else {
    // Room for the meshes' flat faces inside the circles they stand for:
    // the sagitta of a meridian segment and of a segment around at the tread.
    const double pi = units::kPi;
    const double margin = mesh.arc_radius_m * (1.0 - std::cos(mesh.arc_half_angle_rad / mesh.meridian_segments)) +
                          (mesh.arc_centre_radius_m + mesh.arc_radius_m) * (1.0 - std::cos(pi / mesh.around));
    try {
      const RandomPack pack = random_pack({rim_r, mesh.arc_centre_radius_m, mesh.arc_radius_m, margin},
                                          static_cast<std::size_t>(n), r, cfg.time.seed);
      sites = pack.centres_m;
      out.fill_sites = n;
      out.fill_relaxation_sweeps = pack.sweeps;
    } catch (const std::invalid_argument& e) {
      throw InputError(cfg.source_file, "fill.fill_pct", format_number(cfg.fill.fill_pct),
                       "asks for " + std::to_string(n) + " spheres (fill.placement random): " + e.what() +
                           " (lower fill_pct or raise max_count)");
    }
  }
  Particles p;
  p.resize(static_cast<std::size_t>(n));
  SplitMix64 rng{cfg.time.seed};
  const double density = mats.material(sphere_mat).density_kg_per_m3;
  const double spin = start.omega_radps;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    k::Vec3 x0 = sites[i];
    if (jit > 0.0) x0 += k::Vec3{rng.uniform(-jit, jit), rng.uniform(-jit, jit), rng.uniform(-jit, jit)};
    const k::Vec3 x = start.place(x0);
    const k::Vec3 v = start.velocity_at(x);  // the charge starts with the rim's rigid motion
    p.id[i] = static_cast<std::int64_t>(i) + 1;
    p.species[i] = sphere_mat;
    p.radius_m[i] = r;
    p.x_m[i] = x.x; p.y_m[i] = x.y; p.z_m[i] = x.z;
    p.vx_mps[i] = v.x; p.vy_mps[i] = v.y; p.vz_mps[i] = v.z;
    p.wz_radps[i] = spin;
    set_sphere_mass(p, i, density);
  }
  out.spheres = n;
  out.sphere_mass_kg = p.mass_kg.empty() ? 0.0 : p.mass_kg[0];
  out.charge_mass_kg = out.sphere_mass_kg * static_cast<double>(n);

  std::vector<Wall> walls;
  walls.push_back(rim_wall(rim_r, b, cfg.carcass.segments_around, rim_mat));
  const bool chainmail = cfg.carcass.model == CarcassModel::chainmail;
  walls.push_back(carcass_wall(mesh, chainmail, carcass_mat));
  for (Wall& w : walls) drive(w, start);
  out.rim_wall = 0;
  out.carcass_wall = 1;

  try {
    out.carcass = std::make_unique<Carcass>(mesh, cfg.carcass, rim_r, mats, carcass_mat, pad_mat, rim_mat, ts.step_s,
                                            g, start);
  } catch (const std::invalid_argument& e) {  // links too stiff for the step
    throw InputError(cfg.source_file, "carcass.link_stiffness_n_per_m",
                     format_number(cfg.carcass.link_stiffness_n_per_m), e.what());
  }
  if (chainmail) {  // the deformable mesh starts where the net's nodes are, with their masses
    walls[1].vertices_m = out.carcass->positions();
    walls[1].vertex_velocities_mps = out.carcass->velocities();
    const ChainmailNet& net = out.carcass->net();
    walls[1].vertex_inverse_mass_per_kg.resize(net.nodes());
    for (std::uint32_t node = 0; node < net.nodes(); ++node)
      walls[1].vertex_inverse_mass_per_kg[node] = net.is_fixed(node) ? 0.0 : 1.0 / net.node_mass_kg(node);
  }

  SimulationParams sp;
  sp.step_s = ts.step_s;
  sp.skin_m = cfg.neighbour.skin_m > 0.0 ? cfg.neighbour.skin_m : 0.25 * 2.0 * r;
  sp.sort_every_builds = cfg.neighbour.sort_every_builds;
  sp.adaptive_skin = cfg.neighbour.adaptive_skin;
  sp.gravity_mps2 = g;
  out.sim = std::make_unique<Simulation>(std::move(p), std::move(walls), std::move(mats), sp);
  return out;
}

namespace {
// Whether a ray from o along d crosses triangle abc (Moller & Trumbore 1997).
bool ray_crosses(k::Vec3 o, k::Vec3 d, k::Vec3 a, k::Vec3 b, k::Vec3 c) {
  const k::Vec3 e1 = b - a, e2 = c - a, pv = k::cross(d, e2);
  const double det = k::dot(e1, pv);
  if (std::fabs(det) < 1e-300) return false;
  const double inv = 1.0 / det;
  const k::Vec3 tv = o - a;
  const double u = k::dot(tv, pv) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const k::Vec3 qv = k::cross(tv, e1);
  const double v = k::dot(d, qv) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  return k::dot(e2, qv) * inv > 0.0;
}

// The crossings of rays along one direction d with a set of triangles. A ray
// can only cross a triangle whose projection on the plane normal to d holds
// the ray's foot, so the triangles are binned by their projections' boxes
// (padded well beyond round-off) and a ray is tested only against those
// over its foot: the same count as testing every triangle, at a few tests
// a ray instead of thousands.
class RayGrid {
public:
  RayGrid(k::Vec3 d, std::vector<std::array<k::Vec3, 3>> tris) : d_(d), tris_(std::move(tris)) {
    const k::Vec3 helper = std::fabs(d.x) < 0.9 ? k::Vec3{1, 0, 0} : k::Vec3{0, 1, 0};
    e1_ = k::cross(d, helper);
    e1_ = (1.0 / k::norm(e1_)) * e1_;
    e2_ = k::cross(d, e1_);
    e2_ = (1.0 / k::norm(e2_)) * e2_;
    std::vector<std::array<double, 4>> boxes;  // u0, u1, v0, v1
    double u_lo = 1e300, u_hi = -1e300, v_lo = 1e300, v_hi = -1e300, area = 0.0;
    for (const auto& t : tris_) {
      std::array<double, 4> b{1e300, -1e300, 1e300, -1e300};
      for (const k::Vec3& p : t) {
        const double u = k::dot(p, e1_), v = k::dot(p, e2_);
        b = {std::min(b[0], u), std::max(b[1], u), std::min(b[2], v), std::max(b[3], v)};
      }
      const double pad = 1e-9 * (1.0 + std::max({std::fabs(b[0]), std::fabs(b[1]), std::fabs(b[2]), std::fabs(b[3])}));
      b = {b[0] - pad, b[1] + pad, b[2] - pad, b[3] + pad};
      boxes.push_back(b);
      u_lo = std::min(u_lo, b[0]); u_hi = std::max(u_hi, b[1]);
      v_lo = std::min(v_lo, b[2]); v_hi = std::max(v_hi, b[3]);
      area += (b[1] - b[0]) * (b[3] - b[2]);
    }
    if (tris_.empty()) return;
    u0_ = u_lo;
    v0_ = v_lo;
    cell_ = std::max(std::sqrt(area / static_cast<double>(tris_.size())), 1e-9 * (1.0 + (u_hi - u_lo) + (v_hi - v_lo)));
    // A few cells a triangle at most (coarser if a flung node stretched the
    // box: the grid's memory stays that of the triangles).
    auto dims = [&] {
      nu_ = static_cast<long>((u_hi - u_lo) / cell_) + 1;
      nv_ = static_cast<long>((v_hi - v_lo) / cell_) + 1;
    };
    for (dims(); static_cast<double>(nu_) * static_cast<double>(nv_) > 4.0 * static_cast<double>(tris_.size()) + 16.0; dims())
      cell_ *= 2.0;
    cells_.assign(static_cast<std::size_t>(nu_ * nv_), {});
    for (std::size_t t = 0; t < boxes.size(); ++t)
      for (long iu = bin(boxes[t][0], u0_, nu_); iu <= bin(boxes[t][1], u0_, nu_); ++iu)
        for (long iv = bin(boxes[t][2], v0_, nv_); iv <= bin(boxes[t][3], v0_, nv_); ++iv)
          cells_[static_cast<std::size_t>(iu * nv_ + iv)].push_back(static_cast<std::uint32_t>(t));
  }
  int crossings(k::Vec3 o) const {
    if (tris_.empty()) return 0;
    const long iu = bin(k::dot(o, e1_), u0_, nu_), iv = bin(k::dot(o, e2_), v0_, nv_);
    int n = 0;
    for (std::uint32_t t : cells_[static_cast<std::size_t>(iu * nv_ + iv)])
      n += ray_crosses(o, d_, tris_[t][0], tris_[t][1], tris_[t][2]);
    return n;
  }

private:
  long bin(double x, double x0, long n) const {
    return std::clamp<long>(static_cast<long>(std::floor((x - x0) / cell_)), 0, n - 1);
  }
  k::Vec3 d_, e1_, e2_;
  std::vector<std::array<k::Vec3, 3>> tris_;
  double u0_ = 0, v0_ = 0, cell_ = 1;
  long nu_ = 1, nv_ = 1;
  std::vector<std::vector<std::uint32_t>> cells_;
};
}  // namespace

std::int64_t count_escaped(const Particles& p, const Carcass& carcass, const CarcassMesh& mesh, double rim_radius_m,
                           const RimPose& pose) {
  // Fast screen: the closed section of the two meridians nearest the
  // sphere's angle in the rim frame. A sphere it flags is then tested
  // exactly: a ray from its centre crosses the closed surface (carcass and
  // rim band) an odd number of times if and only if the centre is inside.
  const auto n_around = static_cast<std::size_t>(mesh.around);
  const auto rows = static_cast<std::size_t>(mesh.meridian_segments + 1);
  const std::vector<k::Vec3>& x = carcass.positions();
  std::vector<std::vector<std::pair<double, double>>> sections(n_around);
  for (std::size_t ia = 0; ia < n_around; ++ia) {
    auto& poly = sections[ia];
    for (std::size_t im = 0; im < rows; ++im) {
      const k::Vec3 l = pose.to_rim_frame(x[im * n_around + ia]);
      poly.emplace_back(std::hypot(l.x, l.y), l.z);
    }
    poly.emplace_back(rim_radius_m, poly.back().second);
    poly.emplace_back(rim_radius_m, poly.front().second);
  }
  // The rim band between the bead rows, lab frame.
  std::vector<std::array<k::Vec3, 3>> rim_tris;
  const std::size_t last = (rows - 1) * n_around;
  for (std::size_t ia = 0; ia < n_around; ++ia) {
    const std::size_t ib = (ia + 1) % n_around;
    rim_tris.push_back({x[ia], x[ib], x[last + ia]});
    rim_tris.push_back({x[ib], x[last + ib], x[last + ia]});
  }
  std::int64_t escaped = 0;
  const double step = units::kTwoPi / static_cast<double>(n_around);
  const k::Vec3 dir{0.5772156649, 0.3183098862, 0.7071067812};  // no special direction: misses edges
  std::unique_ptr<RayGrid> rays;  // built for the first sphere the screen flags
  for (std::size_t i = 0; i < p.size(); ++i) {
    const k::Vec3 c{p.x_m[i], p.y_m[i], p.z_m[i]};
    const k::Vec3 l = pose.to_rim_frame(c);
    double th = std::atan2(l.y, l.x);
    if (th < 0.0) th += units::kTwoPi;
    const auto lo = static_cast<std::size_t>(std::floor(th / step)) % n_around;
    const std::size_t hi = (lo + 1) % n_around;
    const double rho = std::hypot(l.x, l.y);
    if (inside_meridian(rho, l.z, sections[lo]) || inside_meridian(rho, l.z, sections[hi])) continue;
    if (!rays) {
      std::vector<std::array<k::Vec3, 3>> tris;
      for (const auto& t : mesh.triangles) tris.push_back({x[t[0]], x[t[1]], x[t[2]]});
      tris.insert(tris.end(), rim_tris.begin(), rim_tris.end());
      rays = std::make_unique<RayGrid>(dir, std::move(tris));
    }
    if (rays->crossings(c) % 2 == 0) ++escaped;
  }
  return escaped;
}

}  // namespace pfw::wheel
