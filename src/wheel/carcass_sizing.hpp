#pragma once
// The carcass's meridian (its section through the axle) as a circular arc
// from one bead on the rim out to the tread and back, and the sizing of that
// arc from what the thesis states about the wheel instead of an assumed bead
// width (docs/wheel.md, "The carcass sized from its fill"):
//   - 100 % fill is 21,053 spheres of 0.5 in, "the most the carcass and rim
//     take" (thesis 2.4.2): the carcass's volume is the charge's solid volume
//     over the solid fraction of a full pack;
//   - the ground width is 10-11 in (thesis Table 3-1): the section's width.
// Two facts fix the arc's two free numbers (tread radius, bead position); the
// outer diameter (22-24 in) is then a check, not an input.
namespace pfw::wheel {

struct MeridianArc {
  double rim_radius_m = 0, bead_half_width_m = 0, tread_radius_m = 0;
  // The circle through (rim, -b), (tread, 0), (rim, b) in the (radius, z)
  // plane: its centre at radius centre_radius_m on z = 0, its radius
  // arc_radius_m; the beads at +-half_angle_rad from the tread, in (0, pi).
  double centre_radius_m = 0, arc_radius_m = 0, half_angle_rad = 0;

  // Bead to bead along the mail: the length that a limp, inextensible
  // chainmail keeps whatever shape the charge gives it.
  double length_m() const { return 2.0 * arc_radius_m * half_angle_rad; }
  // The section's widest extent along the axle: at the arc's centre where
  // that lies outside the rim, else at the beads.
  double max_width_m() const {
    return centre_radius_m >= rim_radius_m ? 2.0 * arc_radius_m : 2.0 * bead_half_width_m;
  }
  // The volume inside the arc and outside the rim's cylinder, revolved about
  // the axle (Pappus: the disc's, less the segment that the rim cuts off), m^3.
  double enclosed_volume_m3() const;
  // The tread radius of the same length of mail pulled taut into two straight
  // spans from the beads: the largest any shape of this meridian reaches (the
  // thesis: spun, the carcass grows in diameter and shrinks in width).
  double taut_tread_radius_m() const;
};

// The arc through the beads at +-bead_half_width_m on a rim of rim_radius_m
// and the tread at tread_radius_m. Throws std::invalid_argument unless
// tread > rim > 0 and b > 0.
MeridianArc meridian_arc(double rim_radius_m, double bead_half_width_m, double tread_radius_m);

// The arc of section width ground_width_m on the rim that encloses volume_m3:
// the arc's radius is half the width and its centre outside the rim, so the
// tread lies in [rim + w/2, rim + w): from a half disc on the rim to a full
// disc touching it. Throws std::invalid_argument (saying which volumes the
// width allows) when no such arc encloses the volume.
MeridianArc size_arc_to_hold(double rim_radius_m, double ground_width_m, double volume_m3);

}  // namespace pfw::wheel
