#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ (clang, ASan + UBSan) in build-fuzz/ and runs
# each one for a while on a copy of its seed corpus (docs/fuzzing.md).
#   scripts/fuzz.sh [--seconds N] [--jobs J] [HARNESS...]
#     --seconds N  fuzzing time per harness (default 20; CI uses 20)
#     --jobs J     harnesses fuzzed at the same time (default 1)
#     HARNESS      only these (scene, image, model_ply, ...; default: all)
#     --build-jobs B  the build's parallelism (default: nproc)
#     --seed S     libFuzzer's random seed (default 1, so a CI run is repeatable on one
#                  machine; 0 = a new seed each run, for campaigns)
#
# The seeds of fuzz/corpus/<harness>/ are copied into build-fuzz/work/<harness>/corpus
# (where libFuzzer adds what it finds; the repository's corpus is never written), with
# the inputs of ../shared/badinput added when that folder exists. Findings (crash, leak,
# timeout, out-of-memory) go to build-fuzz/artifacts/<harness>/, logs to
# build-fuzz/logs/<harness>.log. Prints one line per harness; exits 1 if any harness
# found something.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

seconds=20
jobs=1
build_jobs=$(nproc)
seed=1
only=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds=${2:?--seconds needs a number}; shift 2 ;;
    --seconds=*) seconds=${1#*=}; shift ;;
    --jobs) jobs=${2:?--jobs needs a number}; shift 2 ;;
    --jobs=*) jobs=${1#*=}; shift ;;
    --build-jobs) build_jobs=${2:?--build-jobs needs a number}; shift 2 ;;
    --seed) seed=${2:?--seed needs a number}; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "error: fuzz.sh: unknown option '$1'" >&2; exit 2 ;;
    *) only+=("$1"); shift ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -ge 1 ]] || { echo "error: fuzz.sh: --seconds must be a positive integer" >&2; exit 2; }
[[ "$jobs" =~ ^[0-9]+$ && "$jobs" -ge 1 ]] || { echo "error: fuzz.sh: --jobs must be a positive integer" >&2; exit 2; }

# harness  max_len  (the longest input libFuzzer makes; raised to the longest seed so
# every seed runs whole)
harnesses=(
  "scene 16384"
  "image 65536"
  "range_image 65536"
  "model_obj 16384"
  "model_ply 16384"
  "model_stl 16384"
  "model_off 16384"
  "model_gltf 65536"
  "model_glb 65536"
  "brep 4096"
  "palette 4096"
  "match_options 4096"
  "trace 16384"
  "script 4096"
  "brlcad_asc 16384"
  "csg_cache 16384"
  "point_cloud 16384"
  "kitti 4096"
  "nuscenes 8192"
  "opencalib 4096"
  "ms2 4096"
  "batch 16384"
)
if [[ ${#only[@]} -gt 0 ]]; then
  for name in "${only[@]}"; do
    printf '%s\n' "${harnesses[@]}" | grep -q "^$name " || { echo "error: fuzz.sh: no harness '$name'" >&2; exit 2; }
  done
  selected=()
  for h in "${harnesses[@]}"; do
    for name in "${only[@]}"; do [[ "${h%% *}" == "$name" ]] && selected+=("$h"); done
  done
  harnesses=("${selected[@]}")
fi

bash scripts/install-deps.sh --fuzz
build=build-fuzz
# -O1 with line tables only: libFuzzer's usual flags; full -g made the build a fifth
# slower, and CI must finish within 90 minutes on a 2-core machine.
opt=("-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG")
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -DMODELVIEW_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo "${opt[@]}" >/dev/null
else
  cmake -S . -B "$build" -DMODELVIEW_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo "${opt[@]}" >/dev/null
fi
targets=(--target fuzzers)  # every harness (fuzz/CMakeLists.txt)
if [[ ${#only[@]} -gt 0 ]]; then
  targets=()
  for h in "${harnesses[@]}"; do targets+=(--target "fuzz_${h%% *}"); done
fi
cmake --build "$build" -j"$build_jobs" "${targets[@]}"

# Halt on the first report; leaks in system libraries we do not own are suppressed
# (scripts/lsan.supp, as scripts/test.sh --sanitize does).
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:suppressions=$root/scripts/asan.supp"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
for s in /usr/lib/llvm-14/bin/llvm-symbolizer "$(command -v llvm-symbolizer || true)"; do
  [[ -n "$s" && -x "$s" ]] && { export ASAN_SYMBOLIZER_PATH="$s"; break; }
done

badinput="$root/../shared/badinput"
work="$root/$build/work"
logs="$root/$build/logs"
mkdir -p "$work" "$logs"
rm -f "$work"/*.result

# Copies the seeds of harness $1 (and the matching bad inputs) into $2.
make_corpus() {
  local name=$1 dir=$2 f ext i
  rm -rf "$dir"
  mkdir -p "$dir"
  cp -r "$root/fuzz/corpus/$name/." "$dir/"
  [[ -d "$badinput" ]] || return 0
  for f in "$badinput"/*; do
    [[ -f "$f" ]] || continue
    ext=${f##*.}
    case "$name:$ext" in
      scene:yaml | model_gltf:gltf | model_ply:ply | image:png | range_image:png)
        cp "$f" "$dir/badinput-$(basename "$f")" ;;
      trace:jsonl)
        i=0
        while IFS= read -r line || [[ -n "$line" ]]; do
          i=$((i + 1))
          [[ -n "${line//[[:space:]]/}" ]] && printf '%s' "$line" > "$dir/badinput-$(basename "$f" .jsonl)-line$i.json"
        done < "$f" ;;
    esac
  done
}

# Fuzzes harness $1 (max_len $2) and writes its summary line to $work/$1.result.
run_one() {
  set +e  # runs in its own background subshell; every status is looked at below
  local name=$1 max_len=$2
  local exe="$root/$build/fuzz/fuzz_$name" corpus="$work/$name/corpus" art="$root/$build/artifacts/$name"
  local log="$logs/$name.log" longest pid watchdog start end rc execs result artifact what
  make_corpus "$name" "$corpus"
  mkdir -p "$art"
  longest=$(find "$corpus" -type f -printf '%s\n' | sort -n | tail -1)
  [[ -n "$longest" && "$longest" -gt "$max_len" ]] && max_len=$longest
  start=$(date +%s)
  # In a process group of its own (setsid), so that the harness and anything it forked
  # (the sanitizers' symbolizer and heap-profile threads) can be stopped together.
  setsid "$exe" -seed="$seed" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len="$max_len" \
    -print_final_stats=1 -artifact_prefix="$art/" "$corpus" > "$log" 2>&1 < /dev/null &
  pid=$!
  # A harness that does not stop by itself (stuck printing a report, or a hang libFuzzer
  # cannot interrupt) is killed.
  (
    trap 'kill "$sleeper" 2>/dev/null; exit 0' TERM
    sleep $((seconds + 120)) & sleeper=$!
    wait "$sleeper" && kill -9 -- "-$pid" 2>/dev/null
  ) > /dev/null 2>&1 &
  watchdog=$!
  rc=0
  wait "$pid" || rc=$?
  kill "$watchdog" 2>/dev/null
  wait "$watchdog" 2>/dev/null
  kill -9 -- "-$pid" 2>/dev/null  # whatever the harness left running
  end=$(date +%s)
  # libFuzzer leaves through _exit after a finding, past the harness's own cleanup.
  rm -rf /tmp/mv-fuzz."$pid".* "${TMPDIR:-/tmp}"/mv-fuzz."$pid".*

  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  [[ -n "$execs" ]] || execs=$(grep -o '^Done [0-9]* runs' "$log" | tail -1 | grep -o '[0-9]\+' || true)
  [[ -n "$execs" ]] || execs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#' || true)
  [[ -n "$execs" ]] || execs=0
  artifact=$(grep -o 'Test unit written to [^ ]*' "$log" | tail -1 | sed 's/^Test unit written to //' || true)
  artifact=${artifact#"$root/"}
  if [[ $rc -eq 0 ]]; then
    result=ok
  else
    if grep -q 'ERROR: libFuzzer: out-of-memory' "$log"; then
      what="OOM $(grep -oE 'out-of-memory \((malloc\([0-9]+\)|[^)]*)\)' "$log" | head -1 | sed 's/out-of-memory //')"
    elif grep -q 'ERROR: libFuzzer: timeout' "$log"; then
      what=TIMEOUT
    elif grep -q 'ERROR: LeakSanitizer' "$log"; then
      what=LEAK
    elif grep -q 'SUMMARY: AddressSanitizer' "$log"; then
      what="CRASH ($(grep -o 'SUMMARY: AddressSanitizer: [^ ]*' "$log" | head -1 | sed 's/SUMMARY: AddressSanitizer: //'))"
    elif grep -q 'SUMMARY: UndefinedBehaviorSanitizer' "$log"; then
      what="CRASH (ubsan $(grep -o 'runtime error: .*' "$log" | head -1 | cut -c16-80))"
    elif grep -q "terminate called after throwing" "$log"; then
      what="CRASH (uncaught $(grep -o "throwing an instance of '[^']*'" "$log" | head -1 | sed "s/throwing an instance of //"))"
    elif grep -q 'ERROR: libFuzzer: deadly signal' "$log"; then
      what="CRASH (deadly signal)"
    elif [[ $rc -eq 137 ]]; then
      what="HANG (killed after $((seconds + 120)) s)"
    else
      what="CRASH (exit $rc)"
    fi
    result="$what ${artifact:-(no artifact; see $build/logs/$name.log)}"
  fi
  printf '%-12s %10s execs %4s s  %s\n' "$name" "$execs" "$((end - start))" "$result" > "$work/$name.result"
  [[ $rc -eq 0 ]]
}

echo "fuzz: ${#harnesses[@]} harnesses, $seconds s each, $jobs at a time (logs in $build/logs/)" >&2
running=0
for h in "${harnesses[@]}"; do
  if [[ $running -ge $jobs ]]; then
    wait -n || true
    running=$((running - 1))
  fi
  run_one ${h} &
  running=$((running + 1))
done
wait || true

failed=0
printf '%-12s %16s %6s  %s\n' harness executions time result
for h in "${harnesses[@]}"; do
  name=${h%% *}
  if [[ -f "$work/$name.result" ]]; then
    cat "$work/$name.result"
    grep -q '  ok$' "$work/$name.result" || failed=$((failed + 1))
  else
    printf '%-12s %10s execs %4s s  %s\n' "$name" "?" "?" "ERROR (no result; see $build/logs/$name.log)"
    failed=$((failed + 1))
  fi
done
if [[ $failed -gt 0 ]]; then
  echo "fuzz: $failed of ${#harnesses[@]} harnesses found a crash, leak, timeout or out-of-memory (reproduce: $build/fuzz/fuzz_<harness> <artifact>)" >&2
  exit 1
fi
echo "fuzz: all ${#harnesses[@]} harnesses ok" >&2
