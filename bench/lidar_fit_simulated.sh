#!/usr/bin/env bash
# Cars against the exact truth on simulated KITTI-format frames (issue 15, "simulated
# rigs with truth"): every shared Chrono vehicle mesh and the three built-ins, each in
# FRAMES one-vehicle frames of `modelview simulate --format kitti` (seeds SIM_SEED,
# SIM_SEED + 1, ...; ranges 12, 25, 40, 55 m and headings 30, 135, 250, 320 deg in
# turn: --count frames add other vehicles, which the one-model library would not
# describe), re-imported with a model library naming that vehicle, then `modelview match --init perturb` from 3 seeded
# starts (+-1 m, +-15 deg). Prints one line per fit and the success rate (centre
# <= 0.25 m and heading <= 2 deg).
#   bench/lidar_fit_simulated.sh [BUILD_DIR] [SIM_SEED] [FRAMES]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}; sim_seed=${2:-41}; frames=${3:-3}
mv="$PWD/$build/apps/modelview"
shared="$(cd .. && pwd)/shared/data/chrono-vehicle-meshes"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
models=(builtin:apc builtin:tank builtin:truck)
[[ -d "$shared" ]] && models+=("$shared/sedan/sedan_chassis_vis.obj" "$shared/VW_microbus/van_chassis.obj"
  "$shared/Nissan_Patrol/suv_chassis.obj" "$shared/gclass/gd250_Chassis.obj" "$shared/hmmwv/hmmwv_chassis_simple.obj"
  "$shared/M113/meshes/Chassis.obj" "$shared/mtv/meshes/m1078_front.obj" "$shared/MAN_Kat1/meshes/MAN_5t_chassis.obj")
total=0; ok=0; matched=0; matched_ok=0; misses=0; flagged=0
for m in "${models[@]}"; do
  name=$(basename "$m"); d="$work/$name"
  if [[ "$m" == builtin:* ]]; then
    what=(--vehicle "${m#builtin:}")
    printf 'modelview_models: 1\nmodels:\n  - name: vehicle\n    source: %s\n' "$m" > "$d.lib.yaml"
  else
    what=(--model "$m" --up +z --forward +x)
    printf 'modelview_models: 1\nmodels:\n  - name: vehicle\n    source: %s\n    up: "+z"\n    forward: "+x"\n' "$m" > "$d.lib.yaml"
  fi
  for ((f = 0; f < frames; ++f)); do
    id=000000
    ranges=(12 25 40 55); headings=(30 135 250 320)
    "$mv" simulate --format kitti "${what[@]}" --out "$d/f$f" --seed $((sim_seed + f)) --range "${ranges[f % 4]}" \
      --heading "${headings[f % 4]}" > /dev/null
    "$mv" import kitti "$d/f$f" --frame "$id" --library "$d.lib.yaml" --out "$d/s$f/scene.yaml" > /dev/null
    for seed in 1 2 3; do
      out=$("$mv" match "$d/s$f/scene.yaml" --init perturb --seed "$seed" --out "$d/s$f/fit$seed.yaml")
      while read -r line; do
        c=$(sed -n 's/.*centre \([0-9.]*\) m, heading \([0-9.]*\) deg.*/\1 \2/p' <<< "$line")
        [[ -z "$c" ]] && continue
        read -r cm hd <<< "$c"
        pts=$(sed -n 's/^ *[^:]*: \([0-9]*\) points.*/\1/p' <<< "$line")
        good=$(awk -v c="$cm" -v h="$hd" 'BEGIN { print (c <= 0.25 && h <= 2) ? 1 : 0 }')
        # The fit's confidence is on the next line ("confidence: matched (1-sigma ...").
        verdict=$(grep -A1 -F "$line" <<< "$out" | sed -n 's/^ *confidence: \([a-z ]*\) (.*/\1/p' | head -1)
        total=$((total + 1)); ok=$((ok + good))
        if [[ "$verdict" == matched ]]; then matched=$((matched + 1)); matched_ok=$((matched_ok + good)); fi
        if [[ $good == 0 ]]; then misses=$((misses + 1)); [[ "$verdict" == matched ]] || flagged=$((flagged + 1)); fi
        printf '%-26s seed %s start %s: %5s points, centre %s m, heading %s deg, %s%s\n' "$name" $((sim_seed + f)) "$seed" "$pts" "$cm" "$hd" \
          "$verdict" "$([[ $good == 1 ]] || echo '  (miss)')"
      done <<< "$out"
    done
  done
done
echo "success (centre <= 0.25 m, heading <= 2 deg): $ok / $total"
echo "confidence: \"matched\" $matched, right on $matched_ok; $flagged of $misses misses not \"matched\""
