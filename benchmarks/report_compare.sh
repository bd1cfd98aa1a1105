#!/bin/bash
# Wall time of `radiomap report` for two builds, interleaved rounds (BENCHMARKS.md, "report and check").
# usage: benchmarks/report_compare.sh OLD_RADIOMAP NEW_RADIOMAP ROUNDS STORE[:EVAL_JSON]...
# e.g.   benchmarks/report_compare.sh /tmp/old/radiomap build/tools/radiomap 3 \
#            build/demo/corridors.store:build/demo/eval/eval.json W/mine.store
set -euo pipefail
[ $# -ge 4 ] || { sed -n 2,5p "$0" >&2; exit 2; }
old=$1 new=$2 rounds=$3
shift 3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for r in $(seq 1 "$rounds"); do
  for site in "$@"; do
    store=${site%%:*} eval=""
    [ "$site" != "$store" ] && eval="--eval ${site#*:}"
    for which in old new; do
      bin=$old; [ $which = new ] && bin=$new
      rm -rf "$out/r"
      s=$(date +%s.%N)
      "$bin" -q report "$store" $eval --out "$out/r" > /dev/null
      e=$(date +%s.%N)
      pages=$(python3 -c "import json,sys;print(json.load(open(sys.argv[1]))['pdf_pages'])" "$out/r/report.json")
      printf '%s %s round %d: %.2f s, %s pages\n' "$(basename "$store")" $which "$r" "$(echo "$e - $s" | bc)" "$pages"
    done
  done
done
uptime
