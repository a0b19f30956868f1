#include "core/materials.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "pfw/kernels/viscoelastic_damping.hpp"

namespace pfw {

MaterialTable::MaterialTable(const std::vector<MaterialConfig>& materials,
                             const ContactConfig& contact)
    : materials_(materials) {
  const std::size_t n = materials_.size();
  pairs_.resize(n * n);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < n; ++b) {
      const MaterialConfig& m1 = materials_[a];
      const MaterialConfig& m2 = materials_[b];
      PairProperties p;
      p.e_eff_pa = 1.0 / ((1.0 - m1.poisson_ratio * m1.poisson_ratio) / m1.youngs_modulus_pa +
                          (1.0 - m2.poisson_ratio * m2.poisson_ratio) / m2.youngs_modulus_pa);
      p.g_eff_pa = 1.0 / (2.0 * (2.0 - m1.poisson_ratio) * (1.0 + m1.poisson_ratio) / m1.youngs_modulus_pa +
                          2.0 * (2.0 - m2.poisson_ratio) * (1.0 + m2.poisson_ratio) / m2.youngs_modulus_pa);
      p.restitution = std::sqrt(m1.restitution * m2.restitution);
      p.mu = std::sqrt(m1.sliding_friction * m2.sliding_friction);
      p.mu_r = contact.rolling == RollingModel::none
                   ? 0.0 : std::sqrt(m1.rolling_friction * m2.rolling_friction);
      // Tsuji's beta gives the Hertzian contact exactly this restitution
      // (tests/core/test_contact_physics.cpp, Restitution.TsujiFormIsExactForHertz).
      // Floored at zero (contact.limit_damping), the beta that gives the same
      // e with the floor (viscoelastic_damping.hpp).
      p.beta_n = contact.limit_damping ? k::limited_tsuji_beta(p.restitution) : k::tsuji_beta(p.restitution);
      // gamma_t / gamma_n = factor sqrt(S_t / S_n), S_t / S_n = 4 G* / E* (beta_t = factor beta_n).
      p.tangential_damping_ratio = contact.tangential_damping_factor * std::sqrt(4.0 * p.g_eff_pa / p.e_eff_pa);
      p.min_normal_force_n = contact.limit_damping ? 0.0 : -std::numeric_limits<double>::infinity();
      pairs_[a * n + b] = p;
    }
  }
}

int MaterialTable::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < materials_.size(); ++i)
    if (materials_[i].name == name) return static_cast<int>(i);
  throw std::out_of_range("no material named '" + name + "'");
}

}  // namespace pfw
