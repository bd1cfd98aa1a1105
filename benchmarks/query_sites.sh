#!/usr/bin/env bash
# Median whole query (with registration) on every example site's store, through `radiomap eval`, for one or more
# engine variants run interleaved (variant A on every site, then B, ..., repeated ROUNDS times); prints one table row
# per site and variant: the median over the rounds of the evaluation's median query time and its stage medians.
#
#   benchmarks/query_sites.sh RADIOMAP SWEEP_OUT ROUNDS [LABEL[@EXE]=EVAL_ARGS ...]
#
# A variant's @EXE runs that executable instead of RADIOMAP (two builds side by side: "before@/tmp/old/radiomap=").
# SWEEP_OUT is a scripts/sweep.py output folder (its cache/stores and cache/surveys, seed 1 of each site are used);
# with no LABEL=ARGS the defaults alone are timed. Run it on an otherwise idle machine (it says the load average).
set -euo pipefail
exe=$1 out=$2 rounds=$3
shift 3
variants=("defaults=")
[ $# -gt 0 ] && variants=("$@")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$rounds"); do
  for v in "${variants[@]}"; do
    label=${v%%=*} args=${v#*=} run_exe=$exe
    if [[ $label == *@* ]]; then run_exe=${label#*@} label=${label%%@*}; fi
    for store in "$out"/cache/stores/*-seed1-*/store; do
      key=$(basename "$(dirname "$store")")
      site=${key%%-*}
      survey="$out/cache/surveys/${key%-*}/survey"
      run=$(ls -d "$survey"/run* | sed -n 2p)  # the query run: the site's second
      # shellcheck disable=SC2086
      "$run_exe" -q eval "$store" --queries "$run" --out "$tmp/$label-$site-$r" $args > /dev/null
    done
  done
done
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$tmp" "$rounds" "${variants[@]}" <<'EOF'
import glob, json, os, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
variants = [v.split("=", 1)[0].split("@", 1)[0] for v in sys.argv[3:]]
sites = sorted({os.path.basename(d).split("-")[1] for d in glob.glob(os.path.join(tmp, "*"))})
print("| site | variant | median whole query [ms] | verification | registration | queries |")
print("|---|---|---|---|---|---|")
for s in sites:
    for v in variants:
        ev = [json.load(open(os.path.join(tmp, "%s-%s-%d" % (v, s, r), "eval.json"))) for r in range(1, rounds + 1)]
        med = lambda f: statistics.median(f(e) for e in ev)
        print("| %s | %s | %.1f | %.1f | %.1f | %d |" % (s, v, med(lambda e: e["timing_ms"]["median"]),
              med(lambda e: e["timing_ms"]["stages"]["verification"]),
              med(lambda e: e["timing_ms"]["stages"]["registration"]), ev[0]["num_queries"]))
EOF
