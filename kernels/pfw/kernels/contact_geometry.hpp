#pragma once
// Contact geometry of a sphere (centre p, radius r) against another sphere, a
// plane, a disc, the inside of a cylinder and a triangle. Each returns the
// overlap (> 0 in contact) and the unit normal n pointing from the other body
// towards the sphere's centre; the contact point is p - (r - overlap/2) n, the
// middle of the overlap region.
#include "pfw/kernels/config.hpp"
#include "pfw/kernels/vec3.hpp"

namespace pfw::k {

struct ContactGeom {
  double overlap_m = -1.0;  // <= 0: no contact
  Vec3 normal;              // unit, towards the sphere's centre
};

// Contact point on the sphere of radius r: middle of the overlap.
PFW_HD inline Vec3 contact_point(Vec3 p, double r, const ContactGeom& g) {
  return p - (r - 0.5 * g.overlap_m) * g.normal;
}

// Whether two spheres at squared centre distance d2 with radii summing to rs
// touch (coincident centres: no normal, no contact). Where rounding leaves
// a zero overlap they count as touching, with zero force.
PFW_HD inline bool spheres_touch(double d2, double rs) { return d2 < rs * rs && d2 != 0.0; }

// Sphere i against sphere j; normal from j to i.
PFW_HD inline ContactGeom sphere_sphere(Vec3 pi, double ri, Vec3 pj, double rj) {
  ContactGeom g;
  const Vec3 d = pi - pj;
  const double rs = ri + rj;
  const double d2 = norm2(d);
  if (!spheres_touch(d2, rs)) return g;
  const double dist = std::sqrt(d2);
  g.overlap_m = rs - dist;
  g.normal = (1.0 / dist) * d;
  return g;
}

// Half-space wall through `point` with unit `normal` towards the particles.
PFW_HD inline ContactGeom sphere_plane(Vec3 p, double r, Vec3 point, Vec3 normal) {
  ContactGeom g;
  const double dist = dot(p - point, normal);
  if (dist >= r) return g;
  g.overlap_m = r - dist;
  g.normal = normal;
  return g;
}

// A flat disc (plane limited to radius disc_r about `centre`): contact only
// where the sphere's centre projects inside the disc.
PFW_HD inline ContactGeom sphere_disc(Vec3 p, double r, Vec3 centre, Vec3 normal, double disc_r) {
  ContactGeom g = sphere_plane(p, r, centre, normal);
  if (g.overlap_m <= 0.0) return g;
  const Vec3 rel = p - centre;
  const Vec3 radial = rel - dot(rel, normal) * normal;
  if (norm2(radial) > disc_r * disc_r) g.overlap_m = -1.0;
  return g;
}

// The part across the axis of p's offset from a cylinder's axis (through
// `point` along unit `axis`), and false if p is beyond the cylinder's axial
// extent |s| <= half_length (half_length <= 0: infinite).
PFW_HD inline bool cylinder_radial(Vec3 p, Vec3 point, Vec3 axis, double half_length, Vec3& radial) {
  const Vec3 rel = p - point;
  const double s = dot(rel, axis);
  if (half_length > 0.0 && (s > half_length || s < -half_length)) return false;
  radial = rel - s * axis;
  return true;
}

// Inside of a cylinder (radius R; axis and extent as cylinder_radial). Normal
// points from the wall towards the axis.
PFW_HD inline ContactGeom sphere_cylinder_inside(Vec3 p, double r, Vec3 point, Vec3 axis,
                                                 double cyl_r, double half_length) {
  ContactGeom g;
  Vec3 radial;
  if (!cylinder_radial(p, point, axis, half_length, radial)) return g;
  const double rho2 = norm2(radial);
  const double reach = cyl_r - r;  // contact when rho > R - r
  if (reach > 0.0 && rho2 <= reach * reach) return g;
  const double rho = std::sqrt(rho2);
  if (rho == 0.0) return g;  // on the axis of a cylinder thinner than the sphere: undefined
  g.overlap_m = rho + r - cyl_r;
  g.normal = (-1.0 / rho) * radial;
  return g;
}

// Outside of a cylinder (the particles around it: a drum's inner rim, a
// shaft): the same conventions. Normal points from the wall away from the axis.
PFW_HD inline ContactGeom sphere_cylinder_outside(Vec3 p, double r, Vec3 point, Vec3 axis,
                                                  double cyl_r, double half_length) {
  ContactGeom g;
  Vec3 radial;
  if (!cylinder_radial(p, point, axis, half_length, radial)) return g;
  const double rho2 = norm2(radial);
  const double reach = cyl_r + r;  // contact when rho < R + r
  if (rho2 >= reach * reach) return g;
  const double rho = std::sqrt(rho2);
  if (rho == 0.0) return g;  // the centre on the axis: no direction (the sphere is deep inside the wall)
  g.overlap_m = reach - rho;
  g.normal = (1.0 / rho) * radial;
  return g;
}

// Which feature of a triangle holds the closest point: the face, an edge or a
// vertex. Edge and vertex contacts are shared by neighbouring triangles and
// must be counted once (see src/core/walls.cpp).
enum class TriFeature : int { face = 0, edge = 1, vertex = 2 };

struct TriangleGeom {
  ContactGeom geom;
  Vec3 closest;         // closest point on the triangle
  TriFeature feature = TriFeature::face;
};

// Closest point on triangle abc to p: Ericson, Real-Time Collision Detection
// (2005), section 5.1.5, by Voronoi regions.
PFW_HD inline TriangleGeom sphere_triangle(Vec3 p, double r, Vec3 a, Vec3 b, Vec3 c) {
  TriangleGeom t;
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  Vec3 q;
  if (d1 <= 0.0 && d2 <= 0.0) { q = a; t.feature = TriFeature::vertex; }
  else {
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) { q = b; t.feature = TriFeature::vertex; }
    else {
      const double vc = d1 * d4 - d3 * d2;
      if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        q = a + (d1 / (d1 - d3)) * ab; t.feature = TriFeature::edge;
      } else {
        const Vec3 cp = p - c;
        const double d5 = dot(ab, cp), d6 = dot(ac, cp);
        if (d6 >= 0.0 && d5 <= d6) { q = c; t.feature = TriFeature::vertex; }
        else {
          const double vb = d5 * d2 - d1 * d6;
          if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
            q = a + (d2 / (d2 - d6)) * ac; t.feature = TriFeature::edge;
          } else {
            const double va = d3 * d6 - d5 * d4;
            if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
              q = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b); t.feature = TriFeature::edge;
            } else {
              const double denom = 1.0 / (va + vb + vc);
              q = a + (vb * denom) * ab + (vc * denom) * ac; t.feature = TriFeature::face;
            }
          }
        }
      }
    }
  }
  t.closest = q;
  const Vec3 d = p - q;
  const double dist2 = norm2(d);
  if (dist2 >= r * r || dist2 == 0.0) return t;
  const double dist = std::sqrt(dist2);
  t.geom.overlap_m = r - dist;
  t.geom.normal = (1.0 / dist) * d;
  return t;
}

}  // namespace pfw::k
