#!/usr/bin/env bash
# Builds every C++ oracle driver tests/oracles/*.cpp into tests/oracles/bin/<name>.
# Installs CGAL, OpenMesh, Eigen, GMP/MPFR and Boost from Debian when missing
# (pitfalls met on this Debian are in ../shared/ORACLE-NOTES.md).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
need=()
for pkg in libcgal-dev libopenmesh-dev libgmp-dev libmpfr-dev libboost-dev libeigen3-dev g++; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  echo "build.sh: installing ${need[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
fi
mkdir -p "$here/bin"
flags=(-std=c++17 -O2 -DNDEBUG -frounding-math -I/usr/include/eigen3)
libs=(-lOpenMeshCore -lgmp -lmpfr)
pids=()
for src in "$here"/*.cpp; do
  [ -e "$src" ] || continue
  name="$(basename "$src" .cpp)"
  out="$here/bin/$name"
  if [ -x "$out" ] && [ "$out" -nt "$src" ]; then
    echo "build.sh: $name is up to date"
    continue
  fi
  echo "build.sh: compiling $name"
  g++ "${flags[@]}" "$src" -o "$out" "${libs[@]}" &
  pids+=($!)
done
status=0
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit $status
