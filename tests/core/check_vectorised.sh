#!/usr/bin/env bash
# The contact-law loops of the pair pass (src/core/pair_forces.cpp) and of
# the wall pass (src/core/particle_pass.cpp) must stay vectorised:
# a compiler change that lost the vectors would keep every result and only
# cost speed, so no physics test would notice. This reads the object code:
# the baseline copy of each loop must take packed square roots (sqrtpd on
# xmm), the AVX2 copy 4-wide ones (vsqrtpd on ymm), and the copy that is the
# tests' one-contact-at-a-time reference must take none.
#   check_vectorised.sh OBJECT...   (the objects of pfw_core, separate or as one
#                                    ;-separated list as CMake passes it; picks
#                                    pair_forces and particle_pass)
set -euo pipefail
pair_obj="" wall_obj=""
objects=()
for a in "$@"; do IFS=';' read -ra list <<<"$a"; objects+=("${list[@]}"); done
for o in "${objects[@]}"; do
  [[ "$o" == *pair_forces.cpp.o ]] && pair_obj=$o
  [[ "$o" == *particle_pass.cpp.o ]] && wall_obj=$o
done
[ -n "$pair_obj" ] || { echo "no pair_forces object among: $*"; exit 1; }
[ -n "$wall_obj" ] || { echo "no particle_pass object among: $*"; exit 1; }
dis=$(objdump -d --no-show-raw-insn -C "$pair_obj" "$wall_obj")
# Lines of one function: from its label to the next label.
body() { awk -v fn="$1" '/^[0-9a-f]+ </ { inside = index($0, fn) > 0; next } inside' <<<"$dis"; }
fail=0
check() {  # FUNCTION PATTERN WANT(1: present, 0: absent) WHAT
  local n
  n=$(body "$1" | grep -cE "$2" || true)
  if { [ "$3" = 1 ] && [ "$n" -eq 0 ]; } || { [ "$3" = 0 ] && [ "$n" -gt 0 ]; }; then
    echo "FAIL: $1: $4 ($n instructions matching '$2')"; fail=1
  else
    echo "ok: $1: $4 ($n instructions matching '$2')"
  fi
}
# <rolling, periodic>: without rolling resistance, open and periodic.
for periodic in false true; do
  check "law_baseline<false, $periodic>" 'sqrtpd[[:space:]]+%xmm' 1 "packed square roots (2 contacts per instruction)"
  check "law_avx2<false, $periodic>" 'vsqrtpd[[:space:]]+%ymm' 1 "4-wide square roots"
  check "law_scalar<false, $periodic>" 'sqrtpd' 0 "no packed square roots (one contact at a time)"
done
# The wall pass, <rolling>: without rolling resistance.
check "wall_law_baseline<false>" 'sqrtpd[[:space:]]+%xmm' 1 "packed square roots (2 contacts per instruction)"
check "wall_law_avx2<false>" 'vsqrtpd[[:space:]]+%ymm' 1 "4-wide square roots"
check "wall_law_scalar<false>" 'sqrtpd' 0 "no packed square roots (one contact at a time)"
exit $fail
