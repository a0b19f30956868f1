#pragma once
// The identification's trust flags as JSON, shared by `pfwheel identify
// --json` and a drop run's summary.json (header only: pfw_ident itself has no
// JSON; its users link nlohmann_json).
#include <nlohmann/json.hpp>

#include "ident/identify.hpp"

namespace pfw::ident {

// pia.timefit_agreement: whether the PIA and the timefit read the same model
// within their certified errors (docs/identification.md, "Trust flags").
inline nlohmann::json agreement_json(const EstimatorAgreement& a) {
  nlohmann::json j{{"checked", a.checked}, {"agree", a.agree}};
  if (a.checked) {
    j["zeta_relative_difference"] = a.zeta_relative_difference;
    j["fd_relative_difference"] = a.fd_relative_difference;
    j["zeta_tolerance"] = kAgreeZetaRelative;
    j["fd_tolerance"] = kAgreeFdRelative;
  }
  return j;
}

}  // namespace pfw::ident
