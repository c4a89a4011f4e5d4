#!/usr/bin/env bash
# bench/bench_batch.sh: `modelview batch` over one simulated data set, in one run:
# frames/s with 1 and with 2 threads (TBB), with 2 MPI ranks x 1 thread, the journal's
# and the MPI hand-out's cost per frame, peak memory, whether the three result files
# are the same bytes, and a scaling model from the measured per-frame costs.
#   bench/bench_batch.sh MODELVIEW FRAMES [WORKDIR] [--seed S]
# The data set is simulated into WORKDIR/set (kept and reused when it has FRAMES frames).
# Figures: docs/batch.md.
set -euo pipefail
exe=${1:?usage: bench_batch.sh MODELVIEW FRAMES [WORKDIR] [--seed S]}
frames=${2:?frames}
work=${3:-/tmp/mv-bench-batch}
seed=${5:-7}
mkdir -p "$work"
if [[ $(find "$work/set" -maxdepth 1 -name 'frame-*' 2>/dev/null | wc -l) -ne $frames ]]; then
  rm -rf "$work/set"
  /usr/bin/env time -f "simulate: %e s, peak %M KiB" "$exe" simulate --count "$frames" --seed "$seed" --out "$work/set" 2>&1 | grep -v '^\[' | tail -2
fi
run() {  # name, then the command's words
  local name=$1; shift
  rm -rf "${work:?}/$name"
  local t0=$(date +%s.%N)
  "$@" --out "$work/$name" --init perturb --progress none --no-report > "$work/$name.log" 2>&1
  local t1=$(date +%s.%N)
  echo "$name: $(grep '^ran' "$work/$name.log" | sed 's/; results:.*//') [wall $(echo "$t1 - $t0" | bc) s]"
}
run tbb1 "$exe" batch "$work/set" --threads 1
run tbb2 "$exe" batch "$work/set" --threads 2
run mpi2x1 mpirun --allow-run-as-root --oversubscribe -np 2 "$exe" batch "$work/set" --threads 1 --mpi
for r in tbb2 mpi2x1; do
  cmp -s "$work/tbb1/results.jsonl" "$work/$r/results.jsonl" && echo "$r results.jsonl: the same bytes as tbb1" || echo "$r results.jsonl: DIFFERS from tbb1"
done
python3 - "$work" <<'PY'
import json, re, statistics, sys
work = sys.argv[1]
def rate(name):
    m = re.search(r"\(([0-9.]+) frames/s\)", open(f"{work}/{name}.log").read())
    return float(m.group(1))
def handout(name):
    m = re.search(r"hand-out ([0-9.]+) us/frame", open(f"{work}/{name}.log").read())
    return float(m.group(1)) if m else float("nan")
def journal(name):
    m = re.search(r"journal ([0-9.]+) ms/frame", open(f"{work}/{name}.log").read())
    return float(m.group(1)) if m else float("nan")
r1, r2, rm = rate("tbb1"), rate("tbb2"), rate("mpi2x1")
print(f"ratio 2 threads / 1 thread: {r2 / r1:.3f} (target >= 1.8)")
print(f"ratio MPI 2x1 / TBB 2 threads: {rm / r2:.3f} (target within 10%)")
costs = [json.loads(l)["seconds"] for l in open(f"{work}/tbb1/timings.jsonl").read().splitlines()[1:]]
costs.sort()
mean = statistics.mean(costs)
q = lambda p: costs[min(len(costs) - 1, int(p * (len(costs) - 1) + 0.5))]
print(f"per-frame cost (1 thread, {len(costs)} frames): mean {mean:.3f} s, median {q(0.5):.3f}, p95 {q(0.95):.3f}, max {costs[-1]:.3f}")
h = handout("mpi2x1") * 1e-6 + journal("mpi2x1") * 1e-3
print(f"rank 0's serial work per frame: hand-out {handout('mpi2x1'):.0f} us + journal (write, fsync) {journal('mpi2x1') * 1e3:.0f} us")
# The model: N frames on P cores; each core runs frames one after another, frames
# handed out one at a time by rank 0, whose serial work per frame (h: the hand-out and
# the journal's fsync) caps the rate at 1/h frames/s; the last frames leave cores idle
# for about one frame's cost (the tail). Assumes the data set on a shared file system
# that serves every node at the rate of this machine's disk, and network messages as
# cheap as shared memory's (a few KB a frame).
N, nodes, cores = 10**6, 100, 32
P = nodes * cores
compute = N * mean / P
cap = N * h
tail = costs[-1]
T = max(compute, cap) + tail
print(f"projected 10^6 frames on {nodes} nodes x {cores} cores: {T / 3600:.2f} h "
      f"(compute {compute / 3600:.2f} h at {mean:.3f} s a frame per core; rank 0's hand-out alone {cap / 3600:.2f} h; tail {tail:.1f} s)")
PY
