#pragma once
// Walls: planes, discs, cylinders (analytic) and triangle meshes, each with a
// rigid motion (prescribed rotation, or a pose driven from outside, e.g. by
// the wheel's rig). Geometry is kept at t = 0 (body frame) and placed at the
// current pose each step. A deformable mesh (the wheel's carcass) has its
// vertices and their velocities set from outside every step instead; the
// forces of its contacts go back to its vertices. Meshes keep, per particle,
// the triangles within reach (radius + skin) found at the last neighbour build.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rigid_motion.hpp"
#include "core/scene_config.hpp"
#include "core/triangle_mesh.hpp"
#include "pfw/kernels/contact_geometry.hpp"

namespace pfw {

struct Wall {
  std::string name;
  WallKind kind = WallKind::plane;
  int material = 0;
  RigidRotation motion;
  // Geometry at t = 0.
  k::Vec3 point0_m, direction0;   // plane/disc: point, normal; cylinder: point, axis
  double radius_m = 0, half_length_m = 0;  // cylinder radius / half length; disc radius
  bool outward = false;                    // cylinder: particles outside it
  std::vector<k::Vec3> vertices0_m;        // mesh
  std::vector<std::array<int, 3>> triangles;
  // Current pose.
  k::Vec3 point_m, direction;
  std::vector<k::Vec3> vertices_m;
  // Deformable mesh: vertex velocities (lab frame), set with the vertices.
  // The contact point's velocity is interpolated from them; motion then only
  // supplies the wall's angular velocity (for rolling resistance) and the
  // reference frame of the rebuild test.
  bool deformable = false;
  std::vector<k::Vec3> vertex_velocities_mps;
  // Deformable mesh: each vertex's inverse mass, 1/kg (0: held, e.g. a bead
  // on the rim). A contact then has the reduced mass of the sphere and the
  // mesh point it touches, 1 / sum(w_i^2 / m_i) over the triangle's vertices
  // with their barycentric weights w_i (the inertia the contact force meets
  // there). Empty: the wall is infinitely heavy, as every rigid wall.
  std::vector<double> vertex_inverse_mass_per_kg;
  // Mesh: each triangle's plane at the current vertices, refreshed before
  // each force pass (update_triangle_planes). A sphere farther than its
  // radius from a triangle's plane cannot touch the triangle: the contact
  // search throws out most candidates by that test alone.
  struct TrianglePlane {
    k::Vec3 normal;           // (b - a) x (c - a), not normalised (zero for a degenerate triangle: never excludes)
    double offset_m3 = 0;     // normal . a
    double normal2_m4 = 0;    // |normal|^2 (the test compares squares: no square root or division per triangle)
  };
  std::vector<TrianglePlane> triangle_planes;

  // Updates the current pose: a prescribed motion to time t, a driven one as
  // last set; a deformable mesh keeps the vertices it was given.
  void place(double t_s);
  // A mesh's triangle_planes from its current vertices (nothing for other walls).
  void update_triangle_planes();
  // Velocity of the wall's material point at p on element `element` (a
  // deformable mesh interpolates its vertices' velocities).
  k::Vec3 velocity_at(k::Vec3 p, int element) const;
  // A deformable mesh's: the velocity at the point of `element` with these
  // barycentric weights (barycentric_weights), for a caller that has them.
  k::Vec3 velocity_at_weights(int element, const std::array<double, 3>& wgt) const;
  // A cylinder's contact with sphere (p, r): inside or outside it.
  k::ContactGeom cylinder_contact(k::Vec3 p, double r) const {
    return outward ? k::sphere_cylinder_outside(p, r, point_m, direction, radius_m, half_length_m)
                   : k::sphere_cylinder_inside(p, r, point_m, direction, radius_m, half_length_m);
  }
};

// Barycentric coordinates of p (a point on or near triangle abc) projected
// onto the triangle's plane, clamped to the triangle: the weights by which a
// contact force at p is shared among the three vertices.
std::array<double, 3> barycentric_weights(k::Vec3 p, k::Vec3 a, k::Vec3 b, k::Vec3 c);

// Builds the walls of a config; meshes[i] is the mesh of the i-th mesh wall.
std::vector<Wall> make_walls(const SceneConfig& cfg, const std::vector<TriangleMesh>& meshes,
                             const std::vector<std::string>& material_names);

// One wall contact found for a particle this step.
struct WallHit {
  int wall = -1;
  int element = 0;            // triangle index for meshes, 0 otherwise
  k::ContactGeom geom;
};

// Per-particle triangle candidates of all mesh walls (CSR: candidates of
// particle i are entries [start[i], start[i+1])).
struct MeshCandidates {
  std::vector<std::uint32_t> start;
  std::vector<std::uint32_t> wall_and_tri_wall;  // wall index
  std::vector<std::uint32_t> wall_and_tri_tri;   // triangle index
  void clear() { start.clear(); wall_and_tri_wall.clear(); wall_and_tri_tri.clear(); }
};

// Finds the mesh triangles within radius[i] + 2 half_skin_m[i] of each
// particle centre (lab frame, at the walls' current pose).
void build_mesh_candidates(const std::vector<Wall>& walls, const double* x, const double* y,
                           const double* z, const double* radius, const double* half_skin_m, std::size_t n,
                           MeshCandidates& out);

// Whether particle i (centre p, radius r) may touch any wall now: the exact
// test for the analytic walls, "has candidates" for meshes. The force pass
// skips the full contact search for the many particles away from the walls.
inline bool may_touch_a_wall(const std::vector<Wall>& walls, const MeshCandidates& cand, std::size_t i,
                             k::Vec3 p, double r) {
  for (const Wall& w : walls) {
    switch (w.kind) {
      case WallKind::plane:
        if (k::dot(p - w.point_m, w.direction) < r) return true;
        break;
      case WallKind::disc:
        if (k::sphere_disc(p, r, w.point_m, w.direction, w.radius_m).overlap_m > 0.0) return true;
        break;
      case WallKind::cylinder:
        if (w.cylinder_contact(p, r).overlap_m > 0.0) return true;
        break;
      case WallKind::mesh:
        if (!cand.start.empty() && cand.start[i + 1] > cand.start[i]) return true;
        break;
    }
  }
  return false;
}

// All contacts of one particle with the walls, at most max_hits; edge and
// vertex contacts on a mesh that coincide with a face contact or another
// edge/vertex contact of the same particle are dropped so that a sphere
// touching the seam of two triangles feels one contact, not two. A mesh's
// triangle_planes must be those of its current vertices (or empty).
int find_wall_contacts(const std::vector<Wall>& walls, const MeshCandidates& cand, std::size_t i,
                       k::Vec3 p, double r, WallHit* hits, int max_hits);

}  // namespace pfw
