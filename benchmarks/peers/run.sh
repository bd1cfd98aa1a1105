#!/usr/bin/env bash
# Side-by-side registration benchmark against small_gicp (koide3), the rows of BENCHMARKS.md "Registration vs
# small_gicp". None of the peer's code is in this repository: give its install prefix.
#
#   SMALL_GICP_PREFIX=<prefix> benchmarks/peers/run.sh BUILD_DIR DATA_DIR OUT_DIR
#
# How to get the peer (outside the repository, e.g. under /work/peers):
#   git clone https://github.com/koide3/small_gicp /work/peers/small_gicp
#   cmake -S /work/peers/small_gicp -B /work/peers/small_gicp/build -DCMAKE_BUILD_TYPE=Release \
#         -DCMAKE_INSTALL_PREFIX=/work/peers/small_gicp/install
#   cmake --build /work/peers/small_gicp/build -j2 --target install
#   SMALL_GICP_PREFIX=/work/peers/small_gicp/install
#
# DATA_DIR holds corridors.store + corridors_survey/ and mine.store + mine_survey/; missing ones are made here the
# way `make demo` makes the corridors (simulate --seed 1 --lidar-stride 5, build from run0; queries from run1).
# BUILD_DIR is reconfigured with -DRADIOMAP_PEER_SMALL_GICP and gets the peer_gicp target (nothing else rebuilt).
# Debian's Open3D 0.16 (when found, a further peer in peer_gicp) dies with a stack-segment fault inside libOpen3D in
# this harness, so it is left out (--no-open3d).
# Each row: every method on query i before query i + 1, the methods' order rotating every round, 5 rounds, medians.
set -euo pipefail
build=${1:?BUILD_DIR}
data=${2:?DATA_DIR}
out=${3:?OUT_DIR}
: "${SMALL_GICP_PREFIX:?set SMALL_GICP_PREFIX to the install prefix of koide3/small_gicp (see the header)}"
src=$(cd "$(dirname "$0")/../.." && pwd)
rounds=${ROUNDS:-5}

cmake -S "$src" -B "$build" -DRADIOMAP_PEER_SMALL_GICP="$SMALL_GICP_PREFIX" >/dev/null
nice -n 10 cmake --build "$build" -j2 --target peer_gicp radiomap >&2
rm_exe="$build/tools/radiomap"
mkdir -p "$data" "$out"
for site in corridors mine; do
  if [ ! -d "$data/$site.store" ]; then
    "$rm_exe" simulate "$src/examples/sites/$site.json" --out "$data/${site}_survey" --seed 1 --lidar-stride 5
    "$rm_exe" build --trajectory "$data/${site}_survey/run0/trajectory_estimate.tum" \
      --scans "$data/${site}_survey/run0/lidar" --wifi "$data/${site}_survey/run0/wifi.log" --out "$data/$site.store"
  fi
done

{
  echo "machine: $(nproc) cores, load before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo
  echo "### corridors, start 0.5 m / 10 deg off"
  nice -n 10 "$build/benchmarks/peers/peer_gicp" "$data/corridors.store" "$data/corridors_survey/run1" \
    --rounds "$rounds" --no-open3d --offset-m 0.5 --offset-deg 10 --json "$out/gicp_corridors_offset.json"
  echo
  echo "### mine, start 0.5 m / 10 deg off"
  nice -n 10 "$build/benchmarks/peers/peer_gicp" "$data/mine.store" "$data/mine_survey/run1" \
    --rounds "$rounds" --no-open3d --offset-m 0.5 --offset-deg 10 --json "$out/gicp_mine_offset.json"
  echo
  echo "### corridors, from the true pose"
  nice -n 10 "$build/benchmarks/peers/peer_gicp" "$data/corridors.store" "$data/corridors_survey/run1" \
    --rounds "$rounds" --no-open3d --offset-m 0 --offset-deg 0 --json "$out/gicp_corridors_true.json"
  echo
  echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$out/gicp.md"
