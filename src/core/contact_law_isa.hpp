#pragma once
// Which copy of a batched contact-law loop a run takes (the pair pass,
// pair_forces.cpp, and the wall pass, particle_pass.cpp): each loop is
// compiled one contact at a time, with the build's baseline vectors (SSE2
// on x86-64: 2 contacts per instruction) and, on x86 CPUs that have them,
// AVX2 (4). All give the same bits (PairPass.*, WallPass.*).
#include "core/simulation.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#define PFW_HAVE_AVX2_PATH 1
#else
#define PFW_HAVE_AVX2_PATH 0
#endif

namespace pfw {

enum class ContactLawIsa { scalar, baseline, avx2 };

// The copy a setting runs on this CPU.
inline ContactLawIsa contact_law_isa_for(ContactLawVectors v) {
  switch (v) {
    case ContactLawVectors::scalar: return ContactLawIsa::scalar;
    case ContactLawVectors::baseline: return ContactLawIsa::baseline;
    case ContactLawVectors::widest: break;
  }
#if PFW_HAVE_AVX2_PATH
  if (__builtin_cpu_supports("avx2")) return ContactLawIsa::avx2;
#endif
  return ContactLawIsa::baseline;
}

}  // namespace pfw
