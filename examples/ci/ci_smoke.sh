#!/usr/bin/env bash
# The CI steps of gitlab-ci.yml / github-actions.yml, run locally on radiomap's own corridors example:
#   bash examples/ci/ci_smoke.sh [BUILD_DIR] [WORK_DIR]
# Exits with radiomap check's status (0 = every threshold holds, 1 = one failed).
set -euo pipefail
build=${1:-build}
work=${2:-$build/ci-smoke}
rm_exe="$build/tools/radiomap"
mkdir -p "$work"
"$rm_exe" simulate examples/sites/corridors.json --out "$work/survey"
"$rm_exe" build --trajectory "$work/survey/run0/trajectory_estimate.tum" --scans "$work/survey/run0/lidar" \
  --wifi "$work/survey/run0/wifi.log" --out "$work/map.store" --force
set +e
"$rm_exe" check "$work/map.store" --queries "$work/survey/run1" --thresholds examples/ci/thresholds.json \
  --out "$work/check"
status=$?
set -e
"$rm_exe" report "$work/map.store" --eval "$work/check/eval/eval.json" --out "$work/report"
echo "check exit status: $status; JUnit: $work/check/junit.xml; report: $work/report/index.html"
exit $status
