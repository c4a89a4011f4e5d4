#!/usr/bin/env bash
# Installs what ModelView needs, builds it and runs the main job on the built-in
# default scene, writing into out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target modelview
./build/apps/modelview demo --out out/demo "$@"
