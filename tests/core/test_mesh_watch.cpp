// MeshWatch, the local test of a mesh's motion between neighbour builds
// (src/core/mesh_watch.hpp): exact, so every "clear" is checked by brute
// force, and relative, so a bed that moves with its carcass keeps its list.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/mesh_watch.hpp"
#include "pfw/kernels/contact_geometry.hpp"

using namespace pfw;

namespace {

// A wavy sheet of triangles over [0, 1] x [0, 1] at z ~ 0.
Wall sheet(int cells) {
  Wall w;
  w.kind = WallKind::mesh;
  w.deformable = true;
  const double h = 1.0 / cells;
  for (int i = 0; i <= cells; ++i)
    for (int j = 0; j <= cells; ++j) w.vertices_m.push_back({i * h, j * h, 0.02 * std::sin(7.0 * i * h + 3.0 * j * h)});
  auto id = [&](int i, int j) { return i * (cells + 1) + j; };
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j) {
      w.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      w.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  w.vertices0_m = w.vertices_m;
  return w;
}

double distance_to_triangle(const Wall& w, std::size_t t, k::Vec3 p) {
  const auto& tri = w.triangles[t];
  const k::TriangleGeom g = k::sphere_triangle(p, 1.0, w.vertices_m[static_cast<std::size_t>(tri[0])],
                                               w.vertices_m[static_cast<std::size_t>(tri[1])],
                                               w.vertices_m[static_cast<std::size_t>(tri[2])]);
  return k::norm(p - g.closest);
}

}  // namespace

// Random particles above a sheet, random particle and vertex moves: each
// time MeshWatch says clear, no particle may have come within its radius of
// a triangle that was not within r + 2 h of it at the build. 2,000 trials;
// the test asserts both outcomes occur often, so it can fail either way
// (a watch that never says clear, or one that says it wrongly).
TEST(MeshWatch, EveryClearIsExactByBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int clear = 0, not_clear = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Wall> walls{sheet(12)};
    Wall& w = walls[0];
    const std::size_t n = 20;
    const double r = 0.02, h = 0.01;
    std::vector<double> x(n), y(n), z(n), half_skin(n, h);
    for (std::size_t i = 0; i < n; ++i) { x[i] = u(rng); y[i] = u(rng); z[i] = 0.01 + 0.4 * u(rng); }
    // Candidates at the build, by brute force: triangles within r + 2 h.
    std::vector<std::vector<bool>> cand(n, std::vector<bool>(w.triangles.size()));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t t = 0; t < w.triangles.size(); ++t) cand[i][t] = distance_to_triangle(w, t, {x[i], y[i], z[i]}) <= r + 2 * h;
    MeshWatch watch;
    watch.build(walls, x.data(), y.data(), z.data(), half_skin.data(), n, 2.0 * (r + 2.0 * h), r);
    // Moves: a dent of the sheet (up to 0.3, reaching particles beyond the
    // watch radius of 0.08) under a patch, the rest a little; the particles
    // over the patch follow it in part (as a bed riding a carcass does),
    // each also by up to h of its own.
    const double cx = u(rng), cy = u(rng), dent = 0.3 * u(rng), follow = u(rng);
    auto in_patch = [&](double px, double py) { return std::hypot(px - cx, py - cy) < 0.15; };
    std::vector<k::Vec3> dp(n);
    for (std::size_t i = 0; i < n; ++i) {
      k::Vec3 d{h * (u(rng) - 0.5), h * (u(rng) - 0.5), h * (u(rng) - 0.5)};
      if (k::norm(d) > h) d = (h / k::norm(d)) * d;
      if (in_patch(x[i], y[i])) d.z += follow * dent;
      x[i] += d.x; y[i] += d.y; z[i] += d.z;
      dp[i] = d;
    }
    std::vector<std::vector<k::Vec3>> disp(1, std::vector<k::Vec3>(w.vertices_m.size()));
    for (std::size_t v = 0; v < w.vertices_m.size(); ++v) {
      const double dzv = in_patch(w.vertices_m[v].x, w.vertices_m[v].y) ? dent : 0.002 * u(rng);
      w.vertices_m[v].z += dzv;
      disp[0][v] = {0, 0, dzv};
    }
    if (!watch.clear(walls, disp, dp)) {
      ++not_clear;
      continue;
    }
    ++clear;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t t = 0; t < w.triangles.size(); ++t)
        if (!cand[i][t]) {
          ASSERT_GE(distance_to_triangle(w, t, {x[i], y[i], z[i]}), r) << "trial " << trial;
        }
  }
  std::printf("[ mesh_watch ] %d of 2000 trials clear, %d not\n", clear, not_clear);
  EXPECT_GT(clear, 100);
  EXPECT_GT(not_clear, 100);
}

// What the plain test cannot see: the bed and the carcass under it move
// together by more than any skin (the particles' own test passes in a frame
// that moves with them; here the displacements are given in the lab). The
// plain test (largest vertex move against the smallest margin) asks for a
// rebuild; MeshWatch does not, since nothing moved relative to its
// neighbours. The same dent with the particle left behind does ask.
TEST(MeshWatch, ABedMovingWithItsCarcassNeedsNoRebuild) {
  std::vector<Wall> walls{sheet(10)};
  const double r = 0.02, h = 0.01;
  std::vector<double> x{0.5}, y{0.5}, z{0.05}, half_skin{h};
  MeshWatch watch;
  watch.build(walls, x.data(), y.data(), z.data(), half_skin.data(), 1, 2.0 * (r + 2.0 * h), r);
  const std::vector<std::vector<k::Vec3>> disp(1, std::vector<k::Vec3>(walls[0].vertices_m.size(), {0, 0, 0.03}));
  EXPECT_TRUE(watch.clear(walls, disp, {{0.001, 0, 0.03}}));
  EXPECT_FALSE(watch.clear(walls, disp, {{0, 0, 0}}));
}
