#!/usr/bin/env bash
# The demo: radiomap's whole story on the built-in corridors example. Called by `make demo` after the build.
#   simulate two traversals -> build the store from run0 -> render views -> evaluate run1 against it
#   -> survey report (HTML + PDF) -> CI check (JUnit + artifacts)
set -euo pipefail
build=${1:-build}
out=${2:-$build/demo}
site=${DEMO_SITE:-examples/sites/corridors.json}
stride=${DEMO_LIDAR_STRIDE:-5}   # write every 5th 10 Hz LiDAR frame (2 Hz) to keep the demo small
rm_exe="$build/tools/radiomap"
rm -rf "$out"
mkdir -p "$out"
start=$(date +%s)
step() { echo; echo "== [$(( $(date +%s) - start )) s] $*"; }

step "radiomap doctor: off-screen OpenGL (OSMesa, no X server)"
"$rm_exe" doctor --out "$out/doctor.png"

step "radiomap simulate: two traversals of $site"
"$rm_exe" simulate "$site" --out "$out/survey" --seed 1 --lidar-stride "$stride"

step "radiomap build: the map store from run0"
"$rm_exe" build --trajectory "$out/survey/run0/trajectory_estimate.tum" --scans "$out/survey/run0/lidar" \
  --wifi "$out/survey/run0/wifi.log" --out "$out/corridors.store"
"$rm_exe" verify "$out/corridors.store"
"$rm_exe" info "$out/corridors.store"

step "radiomap render: heatmap, coverage, gaps, 3D view"
mkdir -p "$out/views"
"$rm_exe" render heatmap "$out/corridors.store" --out "$out/views/heatmap_strongest.png"
"$rm_exe" render heatmap "$out/corridors.store" --mode coverage --threshold -67 --out "$out/views/coverage_-67.png"
"$rm_exe" render heatmap "$out/corridors.store" --scale requirement --out "$out/views/heatmap_requirement.png"
"$rm_exe" render gaps "$out/corridors.store" --out "$out/views/gaps.png"
"$rm_exe" render view3d "$out/corridors.store" --preset oblique --out "$out/views/view3d_oblique.png"

step "radiomap eval: relocalize every Wi-Fi-rate query of run1 (another traversal) against the store"
"$rm_exe" eval "$out/corridors.store" --queries "$out/survey/run1" --stride 2 --out "$out/eval"
cat "$out/eval/table.md"
"$rm_exe" render trajectory "$out/corridors.store" --eval-json "$out/eval/eval.json" --out "$out/views/eval_trajectory.png"
"$rm_exe" render recall --eval-json "$out/eval/eval.json" --out "$out/views/recall.png"
"$rm_exe" render errors --eval-json "$out/eval/eval.json" --out "$out/views/errors.png"

step "radiomap report: HTML + PDF survey report"
"$rm_exe" report "$out/corridors.store" --eval "$out/eval/eval.json" --out "$out/report"

step "radiomap check: the CI gate (thresholds in examples/ci/thresholds.json)"
set +e
"$rm_exe" check "$out/corridors.store" --queries "$out/survey/run1" --eval "$out/eval/eval.json" \
  --thresholds examples/ci/thresholds.json --out "$out/check"
check_rc=$?
set -e

abs=$(cd "$out" && pwd)
echo
echo "radiomap demo finished in $(( $(date +%s) - start )) s (check exit status: $check_rc)."
echo "  survey report: $abs/report/index.html  (PDF: $abs/report/report.pdf)"
echo "  views:         $abs/views/"
echo "  evaluation:    $abs/eval/table.md, eval.json, eval.csv"
echo "  CI check:      $abs/check/junit.xml, check.json, artifacts/"
echo "  map store:     $abs/corridors.store"
[ "$check_rc" -le 1 ] || exit "$check_rc"   # 1 = a threshold failed: reported above, the demo itself worked
