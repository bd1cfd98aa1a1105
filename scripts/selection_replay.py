#!/usr/bin/env python3
"""Replays the selection stage (method.md C) on the candidate lists a sweep recorded, to compare selection rules on
every site x seed at once without running the engine again. Standard library only.

    scripts/selection_replay.py OUT            # OUT = a scripts/sweep.py output folder (its cache/evals/*-clean)

Per rule and site: the selection-only top-1 (K_f's first is right) and the share of queries with a right place among
the first 5 of K_f (what the verification, which scan-matches the first verify_k = 5, can still pick), each the
mean over the seeds; then the mean over all site x seed runs and the worst site. It replays the rules of
src/reloc/selection*.cpp from the recorded LiDAR and Wi-Fi lists (first 10 of each) and the recorded noise flag;
the weak flag is the recorded one (paper rule) or, for the map-relative test, the recorded one less the queries
whose only failing clause was the AP count and that heard at least the map's median (the store's fingerprints.csv).
The verification itself is not replayed: the figures rank rules, the sweep measures the chosen one.
"""
import collections
import csv
import glob
import json
import math
import os
import re
import statistics
import sys

RADIUS = 3.0  # correct within [m]


def spread(wifi, k=5):
    if len(wifi) < 2:
        return 0.0
    return statistics.median(math.dist(wifi[0]["position"], w["position"]) for w in wifi[1:k])


def union(lidar, wifi, r):
    out = []
    for i in range(max(len(lidar), len(wifi))):
        for src, lst in (("w", wifi), ("l", lidar)):
            if i < len(lst):
                c = lst[i]
                if not any(o[0] != src and math.dist(c["position"], o[1]["position"]) <= r for o in out):
                    out.append((src, c))
    return [c for _, c in out]


def select(lidar, wifi, noisy, weak, r, weak_reranks):
    nl, nw = lidar[:10], wifi[:10]
    if noisy and weak:
        return union(lidar, wifi, r)
    if noisy:
        return wifi
    if weak:
        if not weak_reranks:
            return lidar
        near = [l for l in nl if any(math.dist(l["position"], w["position"]) <= r for w in nw)]
        return near + [l for l in lidar if all(l is not n for n in near)]
    hits = []
    for i, l in enumerate(nl):
        for j, w in enumerate(nw):
            if math.dist(l["position"], w["position"]) <= r:
                hits.append((j, i, l))
                break
    if not hits:
        return union(lidar, wifi, r)
    return [h[2] for h in sorted(hits, key=lambda h: (h[0], h[1]))]


RULES = [
    # name, radius(wifi) or fixed, map-relative weak test, weak Wi-Fi re-ranks K_l
    ("paper: r = 3 m, weak -> K_l", lambda w: 3.0, False, False),
    ("r = 3 m, weak test per map", lambda w: 3.0, True, False),
    ("r = 3 m, weak per map, weak re-ranks K_l", lambda w: 3.0, True, True),
    ("r = spread in [1.5, 3] m, weak per map, re-ranks", lambda w: min(3.0, max(1.5, spread(w))), True, True),
    ("r = spread in [1.5, 5] m, weak per map, re-ranks", lambda w: min(5.0, max(1.5, spread(w))), True, True),
    ("r = spread in [1.5, 10] m, weak per map, re-ranks", lambda w: min(10.0, max(1.5, spread(w))), True, True),
    ("r = 2 x spread in [1.5, 5] m, weak per map, re-ranks", lambda w: min(5.0, max(1.5, 2 * spread(w))), True, True),
]


def map_median_aps(store_dir):
    lines = [ln for ln in open(os.path.join(store_dir, "store", "fingerprints.csv")) if not ln.startswith("#")]
    n = collections.Counter(r["fingerprint"] for r in csv.DictReader(lines) if int(r["rssi_dbm"]) >= -95)
    return statistics.median(n.values()) if n else 0


def main(out):
    evals = sorted(glob.glob(os.path.join(out, "cache", "evals", "*-clean")))
    if not evals:
        sys.exit("selection_replay: no evaluations under %s/cache/evals" % out)
    data = []
    for d in evals:
        store = os.path.join(out, "cache", "stores", os.path.basename(d).rsplit("-e", 1)[0])
        e = json.load(open(os.path.join(d, "eval.json")))
        site, seed = os.path.basename(d).split("-")[0], os.path.basename(d).split("-seed")[1].split("-")[0]
        data.append((site, seed, e, min(3, map_median_aps(store))))
    for name, radius, per_map, reranks in RULES:
        per = collections.defaultdict(list)
        for site, seed, e, need in data:
            top1 = in5 = 0
            for q in e["queries"]:
                f = q["fused"]
                weak = f["wifi_weak"]
                m = re.match(r"only (\d+) APs", f.get("wifi_weak_reason", ""))
                if per_map and weak and m and int(m.group(1)) >= need:
                    weak = False
                kf = select(q["lidar_candidates"], q["wifi_candidates"], f["lidar_noisy"], weak,
                            radius(q["wifi_candidates"]), reranks)
                top1 += bool(kf) and kf[0]["error_m"] <= RADIUS
                in5 += any(c["error_m"] <= RADIUS for c in kf[:5])
            n = max(1, len(e["queries"]))
            per[site].append((100.0 * top1 / n, 100.0 * in5 / n))
        sites = sorted(per)
        for k, label in ((0, "selection top-1"), (1, "right in first 5")):
            site_means = {s: statistics.mean(v[k] for v in per[s]) for s in sites}
            allruns = [v[k] for s in sites for v in per[s]]
            worst = min(sites, key=lambda s: site_means[s])
            print("| %s | %s | %s | %.1f | %.1f (%s) |" % (name if k == 0 else "", label, " | ".join(
                "%.1f" % site_means[s] for s in sites), statistics.mean(allruns), site_means[worst], worst))
    print("\nsites: " + ", ".join(sorted({d[0] for d in data})) + "; runs: %d" % len(data))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
