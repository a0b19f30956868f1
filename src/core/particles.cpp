#include "core/particles.hpp"

#include "common/units.hpp"
#include "pfw/kernels/integrator.hpp"

namespace pfw {

namespace {
template <class T>
void apply(std::vector<T>& v, const std::vector<std::size_t>& order) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void Particles::resize(std::size_t n) {
  id.resize(n); species.resize(n);
  for (auto* v : {&radius_m, &mass_kg, &inv_mass_per_kg, &inv_inertia_per_kg_m2, &x_m, &y_m, &z_m,
                  &vx_mps, &vy_mps, &vz_mps, &wx_radps, &wy_radps, &wz_radps, &fx_n, &fy_n, &fz_n,
                  &tx_nm, &ty_nm, &tz_nm, &ext_fx_n, &ext_fy_n, &ext_fz_n})
    v->resize(n, 0.0);
}

void Particles::permute(const std::vector<std::size_t>& order) {
  apply(id, order); apply(species, order);
  for (auto* v : {&radius_m, &mass_kg, &inv_mass_per_kg, &inv_inertia_per_kg_m2, &x_m, &y_m, &z_m,
                  &vx_mps, &vy_mps, &vz_mps, &wx_radps, &wy_radps, &wz_radps, &fx_n, &fy_n, &fz_n,
                  &tx_nm, &ty_nm, &tz_nm, &ext_fx_n, &ext_fy_n, &ext_fz_n})
    apply(*v, order);
}

void set_sphere_mass(Particles& p, std::size_t i, double density_kg_per_m3) {
  const double r = p.radius_m[i];
  const double m = density_kg_per_m3 * 4.0 / 3.0 * units::kPi * r * r * r;
  p.mass_kg[i] = m;
  p.inv_mass_per_kg[i] = 1.0 / m;
  p.inv_inertia_per_kg_m2[i] = 1.0 / k::solid_sphere_inertia(m, r);
}

}  // namespace pfw
