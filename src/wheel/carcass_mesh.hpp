#pragma once
// The carcass as a ring mesh: a closed surface of revolution about the axle
// (z axis, through the origin) between the two beads, made of nodes, links
// and triangles. Its meridian (the cross-section through the axle) is the
// circular arc from one bead out to the tread and back to the other bead, the
// shape of the carcass pressed outward by a spinning charge. Links are at
// their rest length in this shape: the chainmail is taut there, and slack in
// any shape that shortens them.
#include <array>
#include <cstdint>
#include <vector>

#include "pfw/kernels/vec3.hpp"

namespace pfw::wheel {

struct CarcassGeometry {
  // 24 in outer diameter, the nominal iRings size (brief; thesis abstract).
  double outer_radius_m = 0.3048;
  // A 10 in rim, as on the 23 in ATV tyre the wheel was built to match (brief).
  double rim_radius_m = 0.127;
  // Half the bead-to-bead distance. ASSUMED: 4 in (8 in between beads), a
  // common rim width for 10 in ATV rims; the thesis gives no bead position,
  // only a 10-11 in ground width. To be replaced by a measured value.
  double bead_half_width_m = 0.1016;
  int segments_around = 64;    // circumferential divisions
  int segments_meridian = 24;  // divisions from bead to bead
  // In-plane shear of the mail (a quad net of around and meridian links
  // alone is a mechanism in shear: a cell folds to a rhombus at no cost).
  // 0: no shear resistance (the links above only). > 0: each quad also gets
  // its two diagonals as tension-only links, each slack until the quad has
  // sheared by this angle from its as-built right angle in the sense that
  // lengthens it, then taut: the angle at which a ring weave locks (its
  // rings jam). The quad's diagonals as built are d0; at shear gamma the
  // lengthened one is sqrt(d0^2 + 2 a b sin gamma) for sides a, b.
  double shear_lock_angle_deg = 0.0;
  // An out-of-round carcass as built: the tread radius around the wheel is
  // outer_radius_m + out_of_round_amplitude_m cos(out_of_round_order theta),
  // each meridian the circular arc through the beads and its own tread
  // point, and the links at rest in that shape (the thesis's video shows two
  // bulges: order 2). Order 0 or amplitude 0: round (the present shape).
  int out_of_round_order = 0;
  double out_of_round_amplitude_m = 0.0;
};

struct CarcassMesh {
  int around = 0, meridian_segments = 0;        // node (im, ia) is im * around + ia, im = 0..meridian_segments
  std::vector<k::Vec3> nodes_m;
  std::vector<std::uint8_t> on_bead;            // 1 for the nodes clamped to the rim
  std::vector<std::array<std::uint32_t, 2>> links;
  std::vector<double> link_rest_m;
  // The first `diagonal_links_begin` links run around or along the
  // meridian; those from there on are the quads' diagonals (shear locks),
  // two per quad, in quad order.
  std::size_t diagonal_links_begin = 0;
  std::vector<double> diagonal_quad_area_m2;  // per diagonal link: the area of its quad (for its width)
  std::vector<std::array<std::uint32_t, 3>> triangles;  // normals point out of the tyre
  // The meridian arc: centre radius r_c (in the wheel plane z = 0), radius
  // rho, half angle phi_max (bead at phi = +-phi_max, tread at 0). For an
  // out-of-round carcass, the smallest meridian's (tread radius
  // outer_radius_m - |amplitude|): the section that every meridian encloses,
  // inside which the fill is placed.
  double arc_centre_radius_m = 0, arc_radius_m = 0, arc_half_angle_rad = 0;
  double developed_width_m() const { return 2.0 * arc_radius_m * arc_half_angle_rad; }
  std::uint32_t node(int meridian, int index_around, int n_around) const {
    return static_cast<std::uint32_t>(meridian * n_around + index_around);
  }
};

class ChainmailNet;

// The chainmail net of a carcass mesh: each node carries the mass of a third
// of its triangles' area at the given areal density; bead nodes are fixed
// (clamped to the rim); every mesh link becomes a tension-only link at its
// rest length with the given law.
ChainmailNet make_chainmail(const CarcassMesh& mesh, double areal_density_kg_per_m2,
                            double link_stiffness_n_per_m, double link_damping_ns_per_m);

// Throws std::invalid_argument for a geometry with no carcass (outer radius
// not above the rim, no bead width) or too few segments.
CarcassMesh make_carcass_mesh(const CarcassGeometry& g);

}  // namespace pfw::wheel
