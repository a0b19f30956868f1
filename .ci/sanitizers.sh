#!/usr/bin/env bash
# The sanitizer stage of CI (docs/reliability.md, "Fuzzing and sanitizers"),
# after the default suite; every part must be clean:
#   1. the unit tests (every gtest binary: core, kernels, wheel, rig, io,
#      ident, signal, diagnose, sweep's C++ tests) built with ASan+UBSan (gcc)
#      and run (`ctest --preset asan-unit`);
#   2. the core's OpenMP loops at 2 threads under ThreadSanitizer (clang with
#      LLVM's libomp and its Archer tool, which tells TSan about OpenMP's
#      barriers, reductions and tasks; GNU libgomp is not instrumented, so
#      TSan cannot follow it): `ctest --preset tsan`;
#   3. every fuzz harness for PFW_CI_FUZZ_SECONDS (default 30) over its
#      seed corpus, with ASan+UBSan (.ci/fuzz.sh), fuzz_record_h5 left out
#      (it fuzzes Debian's libhdf5, which crashes on damaged files:
#      tests/fuzz/findings/README.md, section 8).
# Usage: .ci/sanitizers.sh [asan|tsan|fuzz]...   (default: all three)
# Needs clang and libomp-dev (installed here when run as root).
set -euo pipefail
cd "$(dirname "$0")/.."
stages=("$@")
((${#stages[@]})) || stages=(asan tsan fuzz)

if ! command -v clang++ >/dev/null || ! dpkg-query -W -f='${Status}' libomp-dev 2>/dev/null | grep -q "install ok installed"; then
  if [[ $(id -u) -ne 0 ]]; then
    echo "sanitizers.sh: needs clang and libomp-dev (apt-get install -y clang libomp-dev)" >&2
    exit 2
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends clang libomp-dev
fi

for stage in "${stages[@]}"; do
  start=$(date +%s)
  case $stage in
    asan)
      cmake --preset asan >/dev/null
      cmake --build --preset asan-unit
      ctest --preset asan-unit ;;
    tsan)
      cmake --preset tsan >/dev/null
      cmake --build --preset tsan
      ctest --preset tsan ;;
    fuzz)
      PFW_FUZZ_EXCLUDE=fuzz_record_h5 PFW_FUZZ_BUILD_JOBS=2 bash .ci/fuzz.sh "${PFW_CI_FUZZ_SECONDS:-30}" ;;
    *)
      echo "sanitizers.sh: unknown stage '$stage' (asan, tsan, fuzz)" >&2
      exit 2 ;;
  esac
  echo "sanitizers.sh: $stage clean in $(($(date +%s) - start)) s"
done
