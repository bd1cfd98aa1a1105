#!/usr/bin/env bash
# scripts/kill-trials.sh N [BUILD_DIR] [WORK_DIR]
#
# Kill -9 trials of the store writer (issue 15; docs/reliability.md): N trials of `radiomap build --force` (replace)
# and N of `radiomap build --append`, each killed at a random point: a third at a uniformly random time over the
# length of a build, a third in the publish window (right after the build wrote its temporary manifest, the last
# file before the rename), a third at a random time in the last fifth of a build. After every kill:
#   - `radiomap verify STORE` must pass: the store is the previous version or the complete new one, never a mixture;
#   - its store_version must be the previous one or (append) the previous one + 1;
# and every 10 trials, and at the end, a build run to completion must leave no temporary (.STORE.tmp-*, .old-*).
# Prints one line per trial and a summary; exit status 1 when any check failed. KILL_TRIALS_LIDAR_STRIDE (default 2)
# thins the survey's LiDAR frames (a shorter build, more trials per hour on a loaded machine); KILL_TRIALS_MODES
# (default "replace append") picks which trials run (two instances in two WORK_DIRs can run them side by side).
set -euo pipefail
N=${1:?usage: kill-trials.sh N [BUILD_DIR] [WORK_DIR]}
BUILD=${2:-build}
EXE=$(cd "$BUILD" && pwd)/tools/radiomap
SRC=$(cd "$(dirname "$0")/.." && pwd)
WORK=${3:-$(mktemp -d /tmp/radiomap-kill-trials.XXXXXX)}
mkdir -p "$WORK"
cd "$WORK"
[ -x "$EXE" ] || { echo "kill-trials: no $EXE (build first)"; exit 2; }

if [ ! -d survey/run1 ]; then
  "$EXE" -q simulate "$SRC/tests/report/small_site.json" --out survey --lidar-stride "${KILL_TRIALS_LIDAR_STRIDE:-2}" \
    --seed 7 > /dev/null
fi
args() {  # the survey of a run, as build arguments
  echo "--trajectory survey/$1/trajectory_estimate.tum --scans survey/$1/lidar --wifi survey/$1/wifi.log"
}
version() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]+'/manifest.json'))['store_version'])" "$1"; }
temporaries() { find . -maxdepth 1 \( -name '.store.tmp-*' -o -name '.store.old-*' \) | wc -l; }

rm -rf store .store.*
"$EXE" -q build $(args run0) --out store > /dev/null
# How long one build takes here (the kill times are drawn over it).
t0=$(date +%s.%N)
"$EXE" -q build --force $(args run0) --out store > /dev/null
dur=$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$(date +%s.%N)")
echo "kill-trials: one build takes ${dur} s here; $N replace + $N append trials in $WORK"

fail=0 killed=0 finished=0 old=0 new=0 verified=0 cleaned=0 checks=0
trial() {  # $1 = replace|append, $2 = trial number
  local mode=$1 i=$2 kind=$(( $2 % 3 )) before v rc delay
  before=$(version store)
  if [ "$mode" = replace ]; then
    "$EXE" -q build --force $(args run0) --out store > /dev/null 2>&1 &
  else
    "$EXE" -q build --append store $(args run1) > /dev/null 2>&1 &
  fi
  local pid=$!
  case $kind in
    0) delay=$(python3 -c "import random,sys; print(random.uniform(0, 1.1 * float(sys.argv[1])))" "$dur"); sleep "$delay" ;;
    1) while kill -0 "$pid" 2> /dev/null && [ ! -e ".store.tmp-$pid/manifest.json" ]; do sleep 0.002; done
       sleep "$(python3 -c "import random; print(random.uniform(0, 0.02))")" ;;
    2) delay=$(python3 -c "import random,sys; d=float(sys.argv[1]); print(random.uniform(0.8 * d, 1.05 * d))" "$dur")
       sleep "$delay" ;;
  esac
  if kill -9 "$pid" 2> /dev/null; then killed=$((killed + 1)); else finished=$((finished + 1)); fi
  wait "$pid" 2> /dev/null || true
  if "$EXE" -q verify store > /dev/null 2>&1; then verified=$((verified + 1)); else
    echo "FAIL trial $mode $i: the store does not verify"; "$EXE" verify store || true; fail=1
  fi
  v=$(version store)
  if [ "$v" = "$before" ]; then old=$((old + 1));
  elif [ "$mode" = append ] && [ "$v" = $((before + 1)) ]; then new=$((new + 1));
  elif [ "$mode" = replace ] && [ "$v" = 1 ]; then new=$((new + 1));
  else echo "FAIL trial $mode $i: store_version $v after $before"; fail=1; fi
  echo "trial $mode $i (kind $kind): store_version $before -> $v, verify ok"
  if [ $((i % 10)) = 0 ]; then complete_build "$mode"; fi
}
complete_build() {
  checks=$((checks + 1))
  if [ "$1" = replace ]; then "$EXE" -q build --force $(args run0) --out store > /dev/null
  else "$EXE" -q build --append store $(args run1) > /dev/null; fi
  local left; left=$(temporaries)
  if [ "$left" = 0 ]; then cleaned=$((cleaned + 1)); else
    echo "FAIL: $left temporaries left after a complete build:"; ls -a; fail=1
  fi
}
MODES=${KILL_TRIALS_MODES:-replace append}
for mode in $MODES; do
  for i in $(seq 1 "$N"); do trial "$mode" "$i"; done
  complete_build "$mode"
done

total=$((N * $(echo $MODES | wc -w)))
echo "kill-trials: $total trials ($N each of: $MODES): $killed killed, $finished finished before the kill;" \
     "store verified after $verified of $total; previous version kept $old, new version complete $new;" \
     "no temporary left after $cleaned of $checks complete builds"
[ "$fail" = 0 ] && [ "$verified" = "$total" ] && [ "$cleaned" = "$checks" ]
