#!/usr/bin/env bash
# Installs what ModelView needs, builds it and runs the main job on the built-in
# default scene, writing into out/demo/: the scene, a simulated color / FLIR / LADAR
# frame with ground truth, every display and the Figure 1 mosaic; then opens the
# interactive viewer on that frame with the search ready to run (a perturbed start).
# Without a display the viewer falls back to the headless mosaic and exits.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target modelview
./build/apps/modelview demo --out out/demo "$@"
./build/apps/modelview view out/demo/frame/scene.yaml --init perturb --out out/demo/viewer
