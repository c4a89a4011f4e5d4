#!/usr/bin/env bash
# Installs every Debian 12 package ModelView needs to build, test and render.
# Idempotent: quiet and fast when everything is already present. Runs as root
# (or through sudo when available). Pass --bench to add the benchmark-only
# baselines (Open3D), --fuzz to add clang, libFuzzer and the sanitizer runtimes
# (libclang-rt-14-dev) and llvm-symbolizer for scripts/fuzz.sh; both may be given.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev
  libembree-dev libtbb-dev
  libassimp-dev libmeshoptimizer-dev libcgal-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  liblzf-dev
  libceres-dev libnanoflann-dev
  libglfw3-dev libimgui-dev libepoxy-dev
  libegl-mesa0 libgl1-mesa-dri libegl-dev libgl-dev
  xvfb xauth
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin chromium
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
)
for arg in "$@"; do
  case "$arg" in
    --bench) packages+=(libopen3d-dev) ;;
    --fuzz) packages+=(clang libclang-rt-14-dev llvm-14) ;;
    *) echo "error: install-deps: unknown option '$arg' (use --bench, --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "error: install-deps: need root to install: ${missing[*]}" >&2; exit 2; }
  sudo_cmd=(sudo)
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
