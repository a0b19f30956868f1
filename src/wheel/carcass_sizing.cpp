#include "wheel/carcass_sizing.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "common/format.hpp"
#include "common/units.hpp"

namespace pfw::wheel {

double MeridianArc::enclosed_volume_m3() const {
  const double pi = units::kPi, rc = centre_radius_m, rho = arc_radius_m;
  const double disc = 2.0 * pi * (pi * rho * rho) * rc;
  // The segment of the disc at radius < rim: the chord at signed distance d
  // from the centre, half angle alpha = acos(d / rho) in (0, pi); its area
  // rho^2 (alpha - sin alpha cos alpha) and its centroid 2 rho sin^3 alpha /
  // (3 (alpha - sin alpha cos alpha)) from the centre, towards the axle.
  const double d = rc - rim_radius_m;
  if (d >= rho) return disc;
  const double alpha = std::acos(std::max(-1.0, d / rho));
  const double sc = alpha - std::sin(alpha) * std::cos(alpha);
  const double area = rho * rho * sc;
  const double centroid_radius = rc - 2.0 * rho * std::pow(std::sin(alpha), 3) / (3.0 * sc);
  return disc - 2.0 * pi * area * centroid_radius;
}

double MeridianArc::taut_tread_radius_m() const {
  const double half = 0.5 * length_m();
  return rim_radius_m + std::sqrt(half * half - bead_half_width_m * bead_half_width_m);
}

MeridianArc meridian_arc(double rim_radius_m, double bead_half_width_m, double tread_radius_m) {
  const double rr = rim_radius_m, b = bead_half_width_m, tread = tread_radius_m;
  if (!(tread > rr) || !(rr > 0.0) || !(b > 0.0))
    throw std::invalid_argument("carcass: need outer radius > rim radius > 0 and a bead width > 0");
  // (tread - rc)^2 = (rr - rc)^2 + b^2
  MeridianArc a;
  a.rim_radius_m = rr;
  a.bead_half_width_m = b;
  a.tread_radius_m = tread;
  a.centre_radius_m = (tread * tread - rr * rr - b * b) / (2.0 * (tread - rr));
  a.arc_radius_m = tread - a.centre_radius_m;
  a.half_angle_rad = std::atan2(b, rr - a.centre_radius_m);
  return a;
}

MeridianArc size_arc_to_hold(double rim_radius_m, double ground_width_m, double volume_m3) {
  const double rr = rim_radius_m, rho = 0.5 * ground_width_m;
  if (!(rr > 0.0) || !(rho > 0.0) || !(volume_m3 > 0.0))
    throw std::invalid_argument("carcass sizing: need a rim radius, a ground width and a volume > 0");
  const auto arc_at = [&](double tread) {
    const double rc = tread - rho, off = rr - rc;  // off in (-rho, 0]
    return meridian_arc(rr, std::sqrt(std::max(0.0, rho * rho - off * off)), tread);
  };
  // The volume grows with the tread radius over [rr + rho, rr + 2 rho):
  // the disc moves outward and the rim cuts less of it.
  double lo = rr + rho, hi = rr + 2.0 * rho;
  const double v_lo = arc_at(lo).enclosed_volume_m3();
  const double v_hi = 2.0 * units::kPi * units::kPi * rho * rho * (rr + rho);  // the full disc on the rim
  if (!(volume_m3 >= v_lo && volume_m3 < v_hi))
    throw std::invalid_argument("a carcass of section width " + format_number(ground_width_m) + " m on a rim of radius " +
                                format_number(rr) + " m encloses from " + format_number(v_lo) + " to " +
                                format_number(v_hi) + " m^3 (a half to a whole disc); the fill needs " +
                                format_number(volume_m3) + " m^3");
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    const double mid = 0.5 * (lo + hi);
    (arc_at(mid).enclosed_volume_m3() < volume_m3 ? lo : hi) = mid;
  }
  return arc_at(0.5 * (lo + hi));
}

}  // namespace pfw::wheel
