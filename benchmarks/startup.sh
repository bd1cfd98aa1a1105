#!/bin/bash
# Interleaved rounds: CPU (task-clock, ms) of `radiomap --version` and of `radiomap -q import bag` on the corridors
# bag, for two radiomap binaries OLD and NEW (e.g. before/after a link change). Prints per-round figures.
# Usage: benchmarks/startup.sh OLD_RADIOMAP NEW_RADIOMAP BAG [ROUNDS]   (perf is in linux-perf)
OLD=$1; NEW=$2; BAG=$3; R=${4:-11}
tc() { perf stat -e task-clock -x, "$@" 2>&1 >/dev/null | grep task-clock | cut -d, -f1; }
for i in $(seq 1 $R); do
  for b in old new; do
    bin=$OLD; [ $b = new ] && bin=$NEW
    v=$(tc $bin --version)
    rm -rf /tmp/sb_out; w0=$(date +%s.%N); t=$(tc $bin -q import bag $BAG --out /tmp/sb_out); w1=$(date +%s.%N)
    echo "$i $b version_cpu_ms $v import_cpu_ms $t import_wall_s $(echo "$w1 - $w0" | bc)"
  done
done
rm -rf /tmp/sb_out
