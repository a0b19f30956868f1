// The catalogue of candidate effects: one row per candidate, in the order
// the diagnosis reports them. Each candidate is defined in
// candidates/NAME.cpp; adding one is that file and a row here.
#include "diagnose/candidate.hpp"

namespace pfw::diagnose {

namespace candidates {
const Candidate& rotation_locked();
const Candidate& stiffness_nonlinearity();
const Candidate& dry_friction();
const Candidate& contact_loss();
const Candidate& second_mode();
}  // namespace candidates

const std::vector<const Candidate*>& catalogue() {
  static const std::vector<const Candidate*> table{
      &candidates::rotation_locked(),
      &candidates::stiffness_nonlinearity(),
      &candidates::dry_friction(),
      &candidates::contact_loss(),
      &candidates::second_mode(),
  };
  return table;
}

const Candidate* find_candidate(const std::string& name) {
  for (const Candidate* c : catalogue())
    if (c->name() == name) return c;
  return nullptr;
}

}  // namespace pfw::diagnose
