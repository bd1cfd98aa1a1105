#!/bin/bash
# Interleaved rounds of `radiomap build` on one simulated run (e.g. the corridors site at every 10 Hz frame):
# per build the wall time, the CPU time (user + sys), the peak RSS and the manifest's per-stage seconds, then the
# median of each configuration. The machine's load average is printed at the start and the end.
#
# Usage: benchmarks/build_timing.sh RUN_DIR OUT_DIR ROUNDS LABEL=RADIOMAP[,EXTRA_ARGS] ...
#   RUN_DIR: a run of `radiomap simulate` (trajectory_estimate.tum, lidar/, wifi.log), e.g. made by
#     radiomap simulate examples/sites/corridors.json --out SIM --seed 1 --runs run0 --lidar-stride 1
#   OUT_DIR: where the stores go (each build replaces its own; the last store of each label is kept)
#   LABEL=RADIOMAP[,ARGS]: a binary and extra build arguments, commas for spaces, e.g. new2=build/tools/radiomap,--threads,2
set -euo pipefail
RUN=$1; OUT=$2; ROUNDS=$3; shift 3
mkdir -p "$OUT"
echo "load at start: $(cat /proc/loadavg)"
RESULTS=$OUT/results.tsv; : > "$RESULTS"
for r in $(seq 1 "$ROUNDS"); do
  for spec in "$@"; do
    label=${spec%%=*}; rest=${spec#*=}; bin=${rest%%,*}; extra=""
    [ "$rest" != "$bin" ] && extra=$(echo "${rest#*,}" | tr ',' ' ')
    store=$OUT/$label
    # shellcheck disable=SC2086
    /usr/bin/time -f "%e %U %S %M" -o "$OUT/time.txt" "$bin" -q build $extra --force --trajectory "$RUN/trajectory_estimate.tum" \
      --scans "$RUN/lidar" --wifi "$RUN/wifi.log" --out "$store" > /dev/null
    read -r wall user sys rss < "$OUT/time.txt"
    stages=$(python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['timing']['session_0']; print(' '.join(f'{k}={v:.2f}' for k,v in t.items()))" "$store/manifest.json")
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$r" "$label" "$wall" "$user" "$sys" "$rss" "$stages" | tee -a "$RESULTS"
  done
done
echo "load at end: $(cat /proc/loadavg)"
python3 - "$RESULTS" <<'PY'
import statistics, sys
rows = [l.rstrip('\n').split('\t') for l in open(sys.argv[1])]
labels = list(dict.fromkeys(r[1] for r in rows))
print('label\truns\twall_s\tcpu_s(user+sys)\tpeak_rss_MiB (medians)')
for lb in labels:
    rs = [r for r in rows if r[1] == lb]
    med = lambda xs: statistics.median(xs)
    print(f"{lb}\t{len(rs)}\t{med([float(r[2]) for r in rs]):.2f}\t{med([float(r[3]) + float(r[4]) for r in rs]):.2f}\t"
          f"{med([int(r[5]) / 1024 for r in rs]):.0f}")
PY
