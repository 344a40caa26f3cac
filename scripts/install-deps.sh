#!/usr/bin/env bash
# Installs the Debian 12 packages gltf-retime needs: to build and run the tool by default, and with
# --tests also what the test suite, benchmarks and sanitizer pass use. Idempotent: when every package is
# already present it returns without touching apt, so repeated runs cost a dpkg query.
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config
  libtinygltf-dev libdraco-dev libmeshoptimizer-dev libglm-dev nlohmann-json3-dev libcli11-dev libxxhash-dev libssl-dev help2man
  nodejs npm)  # node and npm bundle the preview player (viewer/) at build time
if [[ ${1:-} == --tests ]]; then
  packages+=(libgtest-dev libgmock-dev libbenchmark-dev time clang libclang-rt-14-dev chromium blender python3-numpy
    pybind11-dev python3-pybind11 python3-dev python3-pytest  # the gltf_retime Python module and its tests (python/)
    clang-format  # the format check (scripts/check_format.sh)
    assimp-utils assimp-testmodels  # the converter corpus: assimp's exporter on Debian's test models (tests/converters/)
    slurmctld slurmd slurm-client munge)  # a one-node Slurm cluster runs `--shard auto` (tests/slurm/run.sh)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
# node/npm may come from outside Debian on some machines; only ask apt for them when the commands are absent.
if command -v node >/dev/null && command -v npm >/dev/null; then
  filtered=()
  for p in "${missing[@]}"; do [[ $p == nodejs || $p == npm ]] || filtered+=("$p"); done
  missing=("${filtered[@]}")
fi
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
