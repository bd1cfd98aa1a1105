#!/usr/bin/env bash
# The demo: the whole radiomap story on the built-in example. Called by `make demo` after the build.
set -euo pipefail
build=${1:-build}
out=${2:-$build/demo}
rm -rf "$out"
mkdir -p "$out"
rm_exe="$build/tools/radiomap"
echo "== radiomap doctor: off-screen OpenGL check"
"$rm_exe" doctor --out "$out/doctor.png"
echo
echo "radiomap demo finished. Outputs are in: $(cd "$out" && pwd)"
