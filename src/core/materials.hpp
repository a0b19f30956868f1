#pragma once
// Contact properties of every pair of materials.
//
// Mixing rule (documented in docs/physics.md):
//   1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2                  (Hertz, exact)
//   1/G* = 2(2 - nu1)(1 + nu1)/E1 + 2(2 - nu2)(1 + nu2)/E2  (Mindlin, exact)
//   e, mu, mu_r: geometric mean of the two materials' values (LAMMPS granular's
//   default mixing for its damping and friction coefficients); identical
//   materials give their own value.
// Walls take part as a material of infinite mass and radius.
#include <string>
#include <vector>

#include "core/scene_config.hpp"
#include "pfw/kernels/contact_law.hpp"

namespace pfw {

struct PairProperties {
  double e_eff_pa = 0, g_eff_pa = 0;
  double restitution = 0, beta_n = 0, mu = 0, mu_r = 0;
  double tangential_damping_ratio = 0;  // gamma_t / gamma_n
  double min_normal_force_n = 0;        // contact.limit_damping: 0, else -infinity
};

class MaterialTable {
public:
  MaterialTable(const std::vector<MaterialConfig>& materials, const ContactConfig& contact);

  int index_of(const std::string& name) const;  // throws std::out_of_range
  std::size_t size() const { return materials_.size(); }
  // Whether any pair of materials has rolling resistance.
  bool any_rolling() const {
    for (const PairProperties& p : pairs_) if (p.mu_r > 0.0) return true;
    return false;
  }
  const MaterialConfig& material(int i) const { return materials_[static_cast<std::size_t>(i)]; }
  const PairProperties& pair(int a, int b) const {
    return pairs_[static_cast<std::size_t>(a) * materials_.size() + static_cast<std::size_t>(b)];
  }
  // Kernel coefficients for a contact of materials a and b with the given
  // effective radius and mass.
  k::ContactCoeffs coeffs(int a, int b, double r_eff_m, double m_eff_kg) const {
    const PairProperties& p = pair(a, b);
    return {r_eff_m, m_eff_kg, p.e_eff_pa, p.g_eff_pa, p.beta_n, p.mu, p.mu_r, p.tangential_damping_ratio,
            p.min_normal_force_n};
  }

private:
  std::vector<MaterialConfig> materials_;
  std::vector<PairProperties> pairs_;
};

}  // namespace pfw
