#!/usr/bin/env bash
# Query time under the noise protocol (`radiomap eval --lidar-noise 0.015 --noise-fraction 0.4`, no registration) for
# two or more `radiomap` executables interleaved (A on every site, then B, ..., repeated ROUNDS times), on seed 1 of
# each named site of a scripts/sweep.py output folder; per site and variant the median over the rounds of the
# evaluation's median query time over the queries the profile check ran on, and over every query.
#
#   benchmarks/noisy_queries.sh SWEEP_OUT ROUNDS "SITE ..." LABEL=RADIOMAP [LABEL=RADIOMAP ...]
#
# Run it on an otherwise idle machine (it prints the load average).
set -euo pipefail
out=$1 rounds=$2 sites=$3
shift 3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$rounds"); do
  for v in "$@"; do
    label=${v%%=*} exe=${v#*=}
    for site in $sites; do
      store=$(ls -d "$out"/cache/stores/"$site"-*-seed1-*/store | head -1)
      key=$(basename "$(dirname "$store")")
      run=$(ls -d "$out/cache/surveys/${key%-*}/survey"/run* | sed -n 2p)  # the query run: the site's second
      "$exe" -q eval "$store" --queries "$run" --out "$tmp/$label-$site-$r" --lidar-noise 0.015 --noise-fraction 0.4 \
        --no-registration > /dev/null
    done
  done
done
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$tmp" <<'PY'
import glob, json, os, statistics, sys
rows = {}
for d in sorted(glob.glob(os.path.join(sys.argv[1], "*"))):
    label, site, _ = os.path.basename(d).rsplit("-", 2)
    q = json.load(open(os.path.join(d, "eval.json")))["queries"]
    chk = [x["time_ms"] for x in q if (x.get("profile_check") or {}).get("attempted")]
    rows.setdefault((site, label), []).append((statistics.median(chk) if chk else float("nan"),
                                              statistics.median(x["time_ms"] for x in q), len(chk), len(q)))
print("| site | variant | checked queries: median [ms] (per round) | every query: median [ms] | checked / queries |")
print("|---|---|---|---|---|")
for (site, label), v in sorted(rows.items()):
    print("| %s | %s | %.1f (%s) | %.1f | %d / %d |" % (site, label, statistics.median(x[0] for x in v),
          ", ".join("%.1f" % x[0] for x in v), statistics.median(x[1] for x in v), v[0][2], v[0][3]))
PY
