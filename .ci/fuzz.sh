#!/usr/bin/env bash
# Fuzzes every parser of user input (tests/fuzz/README.md): builds the fuzz
# preset (clang, libFuzzer, ASan+UBSan) and runs each harness for SECONDS over
# a scratch copy of its seed corpus, one at a time (one core).
#
#   .ci/fuzz.sh [SECONDS] [HARNESS...]     SECONDS per harness, default 60;
#                                          HARNESS: fuzz_stl ... (default: all)
#
# Exit 0: no finding; 1: some harness found something (crash, sanitizer
# report, leak, timeout, out of memory: the input and the fuzzer's log are in
# build/fuzz/fuzz-findings/<harness>/); 2: bad arguments or the build failed.
# Environment: PFW_FUZZ_BUILD_JOBS (default 1), PFW_FUZZ_RSS_LIMIT_MB (2048),
# PFW_FUZZ_TIMEOUT (seconds one input may take, default 30; 60 for sweeps),
# PFW_FUZZ_EXCLUDE (harnesses to leave out of the default set, e.g.
# "fuzz_record_h5": it mostly fuzzes libhdf5, which does not survive it),
# PFW_FUZZ_MEASURE=cpu (SECONDS are the harness's own CPU seconds, not wall
# seconds: for a campaign beside other work on the same cores, run in
# pieces of at most 600 s of wall time over one corpus until it has had
# them; the table's "seconds" are then CPU seconds), PFW_FUZZ_PAST_HDF5=1
# (an input that fails inside Debian's libhdf5, which pfwheel can neither
# fix nor catch, tests/fuzz/findings/README.md section 8, is put aside in
# <work>/libhdf5/ and counted, and the fuzzer starts again over the same
# corpus until it has had its seconds; any other failure is a finding: for
# fuzz_record_h5. libFuzzer's -fork mode would go on by itself, but it
# keeps a leak as an empty input), PFW_FUZZ_CONTINUE=1 (go on from the
# corpus that an earlier run left in <work>, not from the seeds).
# libFuzzer's slow-unit reports (an input that took over 10 s, which a
# starved machine gives) are put aside in <work>/slow/ with the time each
# takes replayed; a hang is a timeout, a finding.
set -uo pipefail
cd "$(dirname "$0")/.."

secs=${1:-60}
if ! [[ $secs =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: $0 [SECONDS] [HARNESS...]" >&2
  exit 2
fi
shift $(($# > 0 ? 1 : 0))

# clang with libFuzzer and the sanitizer runtimes, and LLVM's OpenMP (the
# project needs OpenMP): Debian bookworm's clang 14.
if ! command -v clang++ >/dev/null || ! dpkg-query -W -f='${Status}' libomp-dev 2>/dev/null | grep -q "install ok installed"; then
  if [[ $(id -u) -ne 0 ]]; then
    echo "fuzz.sh: needs clang and libomp-dev (apt-get install -y clang libomp-dev)" >&2
    exit 2
  fi
  bash .ci/install-deps.sh
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends clang libomp-dev || exit 2
fi

cmake --preset fuzz >/dev/null || exit 2
cmake --build --preset fuzz -j "${PFW_FUZZ_BUILD_JOBS:-1}" || exit 2

if (($# > 0)); then
  harnesses=("$@")
else
  harnesses=()
  for f in tests/fuzz/fuzz_*.cpp; do
    h=$(basename "$f" .cpp)
    [[ " ${PFW_FUZZ_EXCLUDE:-} " == *" $h "* ]] || harnesses+=("$h")
  done
fi

# cpu_ms: the CPU milliseconds (user + system) of this shell's finished
# children so far (milliseconds: a piece that fails inside libhdf5 at once
# takes well under a second). `times` runs in this shell: in a command
# substitution's subshell it would count that subshell's children, none.
times_file=$(mktemp)
trap 'rm -f "$times_file"' EXIT
children_cpu_ms() {
  local lines
  times >"$times_file"
  mapfile -t lines <"$times_file"  # "0m12.345s 0m1.234s" (the children's line is the second)
  cpu_ms=0
  [[ ${lines[1]:-} =~ ^([0-9]+)m([0-9]+)\.([0-9]{3})s\ ([0-9]+)m([0-9]+)\.([0-9]{3})s$ ]] || return 0
  local r=("${BASH_REMATCH[@]}")
  cpu_ms=$(((10#${r[1]} * 60 + 10#${r[2]}) * 1000 + 10#${r[3]} + (10#${r[4]} * 60 + 10#${r[5]}) * 1000 + 10#${r[6]}))
}

# Where an input the fuzzer kept fails: "libhdf5" when the first frame of
# its report that is not the sanitizers', libFuzzer's or the C and C++
# runtimes' is in libhdf5, else that frame (a finding). The report is the
# fuzzer's own, from its log (a leak may not come back when its input is
# replayed alone: libhdf5 keeps free lists across inputs); an input without
# one is replayed.
first_frame() {
  local line
  while IFS= read -r line; do
    [[ $line =~ ^\ +#[0-9]+\  ]] || continue
    # (glibc's frames are named by its object or, with its debug symbols, by
    # its sources: string/../sysdeps/x86_64/multiarch/memmove-....S; a frame
    # of the harness binary without a source line is the sanitizers' or
    # libFuzzer's: ASan's strdup, say, whose caller is the one to blame)
    [[ $line =~ \ \(/[^\)]*/tests/fuzz/fuzz_[a-z0-9_]+\+0x[0-9a-f]+\) ]] && continue
    [[ $line =~ __interceptor_|\ in\ (malloc|calloc|realloc|free|operator\ new|operator\ delete)|__asan|__sanitizer|__ubsan|__lsan|fuzzer::|libc\.so|\ (string|sysdeps|csu|stdlib|libio|malloc|nptl)/|libstdc\+\+|libgcc_s ]] && continue
    [[ $line == *libhdf5* ]] && { echo libhdf5; return; }
    echo "${line#"${line%%[![:space:]]*}"}"
    return
  done
  echo "no stack"
}
where_it_fails() {
  local harness=$1 input=$2 log=$3 report
  report=$(awk -v name="$(basename "$input")" '
    /==[0-9]+==ERROR|ERROR: libFuzzer|==pfw-fuzz==/ { block = "" }
    { block = block $0 "\n" }
    index($0, "Test unit written to") && index($0, name) { printf "%s", block; exit }' "$log")
  # An out-of-memory report by resident size ("used: N Mb") shows the heap's
  # largest live blocks, not what grew: the input is replayed with ASan
  # refusing any one allocation past the limit, which reports the
  # allocation's stack (libFuzzer's own malloc limit missed a 25 GB malloc
  # inside libhdf5 on 2026-12-25).
  if [[ $report == *"#0 "* && $report != *"out-of-memory (used:"* ]]; then
    first_frame <<<"$report"
  else
    first_frame < <(ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}max_allocation_size_mb=$rss" OMP_NUM_THREADS=1 \
      timeout 300 "$bin/$harness" -timeout=30 -rss_limit_mb="$rss" "$input" 2>&1)
  fi
}

bin=build/fuzz/tests/fuzz
work=build/fuzz/fuzz-work
findings=build/fuzz/fuzz-findings
rss=${PFW_FUZZ_RSS_LIMIT_MB:-2048}
failed=()
printf '%-20s %8s %10s %8s %7s  %s\n' harness seconds execs cov ft result
for h in "${harnesses[@]}"; do
  if [[ ! -x $bin/$h ]]; then
    echo "fuzz.sh: no harness $bin/$h" >&2
    exit 2
  fi
  w=$work/$h
  if [[ ${PFW_FUZZ_CONTINUE:-0} == 1 && -d $w/corpus ]]; then
    rm -rf "$w/artifacts"
  else
    rm -rf "$w"
    mkdir -p "$w/corpus"
    cp tests/fuzz/corpus/"$h"/* "$w/corpus/" 2>/dev/null || true
  fi
  mkdir -p "$w/artifacts" "$w/slow" "$w/libhdf5"
  args=(-rss_limit_mb="$rss" -print_final_stats=1 -artifact_prefix="$PWD/$w/artifacts/")
  case $h in
    fuzz_sweep_file) args+=(-timeout="${PFW_FUZZ_TIMEOUT:-60}" -dict=tests/fuzz/yaml.dict) ;;
    fuzz_scene_config | fuzz_wheel_config) args+=(-timeout="${PFW_FUZZ_TIMEOUT:-30}" -dict=tests/fuzz/yaml.dict) ;;
    *) args+=(-timeout="${PFW_FUZZ_TIMEOUT:-30}") ;;
  esac
  used=0 used_ms=0 upstream=0
  : >"$w/fuzz.log"
  while :; do
    piece=$((secs - used))
    [[ ${PFW_FUZZ_MEASURE:-wall} == cpu ]] && ((piece > 600)) && piece=600
    children_cpu_ms
    before=$cpu_ms start=$SECONDS
    OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive "$bin/$h" "${args[@]}" -max_total_time="$piece" "$w/corpus" \
      >>"$w/fuzz.log" 2>&1
    rc=$?
    children_cpu_ms
    if [[ ${PFW_FUZZ_MEASURE:-wall} == cpu ]]; then
      ((cpu_ms > before)) || { echo "fuzz.sh: $h took no CPU time" >&2; break; }
      used_ms=$((used_ms + cpu_ms - before))
      used=$((used_ms / 1000))
    else
      used=$((used + (SECONDS - start > 0 ? SECONDS - start : 1)))
    fi
    for a in "$w"/artifacts/slow-unit-*; do  # slow, not failed: put aside with its replay's time
      [[ -e $a ]] || continue
      t0=$SECONDS
      OMP_NUM_THREADS=1 timeout 300 "$bin/$h" "$a" >/dev/null 2>&1
      echo "fuzz.sh: $(basename "$a") replays in about $((SECONDS - t0)) s" >>"$w/fuzz.log"
      mv "$a" "$w/slow/"
    done
    if ((rc != 0)) && [[ ${PFW_FUZZ_PAST_HDF5:-0} == 1 ]]; then
      for a in "$w"/artifacts/*; do
        [[ -e $a ]] || continue
        where=$(where_it_fails "$h" "$a" "$w/fuzz.log")
        if [[ $where == libhdf5 ]]; then
          mv "$a" "$w/libhdf5/"
          upstream=$((upstream + 1))
        else
          echo "fuzz.sh: $(basename "$a") fails at: $where" >>"$w/fuzz.log"
        fi
      done
      [[ -z $(ls -A "$w/artifacts") ]] && rc=0  # only libhdf5's: go on
    fi
    ((rc == 0 && used < secs)) && [[ -z $(ls -A "$w/artifacts") ]] || break
  done
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$w/fuzz.log" | awk '{n += $1} END {print n}')
  last=$(grep -E '^#[0-9]+.*cov: ' "$w/fuzz.log" | tail -1)
  cov=$(sed -nE 's/.*cov: ([0-9]+).*/\1/p' <<<"$last")
  ft=$(sed -nE 's/.*ft: ([0-9]+).*/\1/p' <<<"$last")
  result=ok
  ((upstream)) && result="ok ($upstream failures inside libhdf5, $(ls "$w/libhdf5" | wc -l) inputs: $w/libhdf5)"
  slow=$(ls "$w/slow" | wc -l)
  ((slow)) && result="$result; $slow slow-unit reports, their replay times in $w/fuzz.log"
  if ((rc != 0)) || [[ -n $(ls -A "$w/artifacts") ]]; then
    result="FINDING (exit $rc)"
    failed+=("$h")
    mkdir -p "$findings/$h"
    cp "$w"/artifacts/* "$w/fuzz.log" "$findings/$h/" 2>/dev/null
  fi
  printf '%-20s %8s %10s %8s %7s  %s\n' "$h" "$used" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$result"
done

if ((${#failed[@]})); then
  for h in "${failed[@]}"; do
    echo
    echo "=== $h: $(ls "$findings/$h" | grep -v '^fuzz.log$' | tr '\n' ' ')"
    grep -E '==pfw-fuzz==|ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|SUMMARY:' "$findings/$h/fuzz.log" | head -5
    echo "(reproduce: $bin/$h $findings/$h/<input>; whole log: $findings/$h/fuzz.log)"
  done
  exit 1
fi
echo "fuzz.sh: no findings"
