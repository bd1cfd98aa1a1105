#!/usr/bin/env python3
"""Replays the verification's final ordering (docs/engine.md) on the scan-match results a sweep recorded, to compare
ways of ordering the verified candidates on every site x seed at once without running the engine again. Standard
library only.

    scripts/verify_replay.py OUT [OUT ...] [KEY=VALUE ...]
    scripts/verify_replay.py --check OUT [OUT ...]   # the engine's rule replayed = its answers (exit 1 if not)
        # OUT = a scripts/sweep.py output folder (its cache/evals/*-clean); KEY=VALUE keeps the evaluations whose
        # eval.json config has that value (e.g. verify_extra_k=3), when one OUT holds several variants

For every clean evaluation's query whose verification was attempted, each rule picks one of the recorded
verification entries (each a scan-matched pose with its score and its error against the ground truth); a query
without one keeps the engine's answer. The figure is the fused top-1 (within 3 m) per site (mean over its seeds),
the mean over all site x seed runs and the worst site. The first rule orders by the scan-match score alone
(`--verify-wifi-floor 1`), the second is the engine's default and reproduces the sweep's `fused` row (--check
asserts it query by query); the others weight each entry's score by how well its matched position agrees with the
Wi-Fi candidates (a kernel over the first WIFI_K fingerprints' positions, each weighted by
its rank or uniformly, of width the query's agreement radius: src/reloc/selection_scale.cpp). The candidates the
verification never matched (beyond verify_k) are not replayed: the figures rank rules, the sweep measures the
chosen one.
"""
import collections
import glob
import json
import math
import os
import statistics
import sys

RADIUS = 3.0  # correct within [m]


def spread(wifi, k=5):
    if len(wifi) < 2:
        return 0.0
    return statistics.median(math.dist(wifi[0]["position"], w["position"]) for w in wifi[1:k])


def agree_radius(wifi, lo=1.5, hi=5.0):
    return min(hi, max(lo, spread(wifi)))


def wifi_support(p, wifi, k, sigma, weights="rank"):
    """Kernel density of the first k Wi-Fi candidates at p, in [0, 1] (1 = all weight at p); candidate j (0-based)
    weighs 1 / (j + 1) ("rank") or 1 ("uniform"), whatever the scorer's scale."""
    ws = [1.0 / (j + 1) if weights == "rank" else 1.0 for j in range(min(k, len(wifi)))]
    tot = sum(ws)
    if tot <= 0:
        return 0.0
    return sum(s * math.exp(-math.dist(p[:2], w["position"][:2]) ** 2 / (2 * sigma * sigma)) for s, w in zip(ws, wifi)) / tot


def engine_sigma(wifi, factor):
    """The engine's support kernel width: factor x the Wi-Fi candidates' spread, at least 1.5 m (relocalizer.cpp)."""
    return max(1.5, factor * spread(wifi))


def pick(entries, wifi, rule):
    kind = rule["kind"]
    if kind == "score" or not wifi:  # entries are in the engine's order: the highest score is not always first
        return max(entries, key=lambda e: e["score"])
    if rule.get("engine_sigma"):
        sig = engine_sigma(wifi, rule["sigma_factor"])
    else:
        sig = rule.get("sigma_factor", 1.0) * agree_radius(wifi, hi=rule.get("sigma_max", 5.0))
    sup = [wifi_support(e["position"], wifi, rule.get("k", 10), sig, rule.get("weights", "rank")) for e in entries]
    top = max(sup)
    best, best_v = entries[0], -1e300
    for e, s in zip(entries, sup):
        rel = s / top if top > 0 else 0.0
        if kind == "mult":
            v = e["score"] * (rule["floor"] + (1 - rule["floor"]) * rel)
        elif kind == "margin":  # only among entries within a margin of the best score
            v = rel if e["score"] >= entries[0]["score"] * (1 - rule["margin"]) else -1.0 + e["score"]
        else:
            raise ValueError(kind)
        if v > best_v + 1e-12:
            best, best_v = e, v
    return best


# The engine's defaults (RelocConfig: verify_wifi_floor 0.5, verify_wifi_sigma_factor 2, selection.wifi_k 10,
# agree_radius_min_m 1.5, agree_spread_k 5; verify_wifi_weak_weight 0.5 is the "half weight when weak" gate).
ENGINE = {"name": "engine default: score x (0.50 + 0.50 support), sigma 2 spread (no ceiling), rank 10",
          "kind": "mult", "floor": 0.5, "sigma_factor": 2.0, "k": 10, "weights": "rank", "engine_sigma": True}
RULES = [{"name": "highest scan-match score (verify_wifi_floor 1)", "kind": "score"}, ENGINE]
for floor in (0.0, 0.25, 0.5, 0.75):
    for sf in (1.0, 2.0):
        for k, wts in ((10, "rank"), (5, "uniform"), (10, "uniform")):
            RULES.append({"name": "score x (%.2f + %.2f support), sigma %.0f r, %s %d" % (floor, 1 - floor, sf, wts, k),
                          "kind": "mult", "floor": floor, "sigma_factor": sf, "k": k, "weights": wts})
for floor in (0.5, 0.75, 0.9):
    for sf in (1.0, 2.0):
        for k, wts in ((10, "rank"), (5, "uniform"), (10, "uniform")):
            RULES.append({"name": "score x (%.2f + %.2f support), sigma %.0f spread (no ceiling), %s %d" % (
                floor, 1 - floor, sf, wts, k), "kind": "mult", "floor": floor, "sigma_factor": sf, "k": k,
                "weights": wts, "sigma_max": 1e9})
for margin in (0.05, 0.1, 0.2, 0.3):
    RULES.append({"name": "most Wi-Fi support within %.0f %% of the best score" % (100 * margin), "kind": "margin",
                  "margin": margin})


def load(outs, where):
    data = []
    for out in outs:
        for d in sorted(glob.glob(os.path.join(out, "cache", "evals", "*-clean"))):
            base = os.path.basename(d)
            e = json.load(open(os.path.join(d, "eval.json")))
            if all(str(e["config"].get(k, "")) == v for k, v in where):
                data.append((base.split("-")[0], base.split("-seed")[1].split("-")[0], e))
    return data


def check_engine(data):
    """The engine's own rule replayed from the recorded entries: each entry's Wi-Fi support recomputed from the
    query's Wi-Fi candidates (positions as eval.json rounds them), and the entry the rule picks from the recorded
    scores and supports, must be the engine's answer (its first verified entry) on every query. Returns the number
    of mismatches."""
    bad = checked = 0
    for site, seed, e in data:
        cfg = e["config"]
        if abs(cfg.get("verify_wifi_floor", 1.0) - ENGINE["floor"]) > 1e-9 or abs(
                cfg.get("verify_wifi_sigma", 0.0) - ENGINE["sigma_factor"]) > 1e-9:
            continue
        for q in e["queries"]:
            v = q.get("verification") or {}
            ents, wifi = v.get("entries") or [], q["wifi_candidates"]
            if not v.get("attempted") or not ents:
                continue
            checked += 1
            sig = engine_sigma(wifi, ENGINE["sigma_factor"]) if wifi else 0.0
            for x in ents:
                s = wifi_support(x["position"], wifi, 10, sig) if wifi else 0.0
                if abs(s - x["wifi_support"]) > 1e-4:
                    bad += 1
                    print("%s seed %s query %d: support %.6f, engine %.6f" % (site, seed, q["index"], s,
                                                                            x["wifi_support"]))
            top = v.get("wifi_support_max") or 0.0
            # where the radio was judged weak (lidar_only), its support weighs verify_wifi_weak_weight of the usual
            floor = ENGINE["floor"]
            if q["fused"]["branch"] == "lidar_only":
                floor = 1.0 - (1.0 - floor) * cfg.get("verify_wifi_weak_weight", 1.0)
            if top > 0 and "wifi_floor" in v and abs(v["wifi_floor"] - floor) > 1e-9:
                bad += 1
                print("%s seed %s query %d: floor %.3f, engine %.3f" % (site, seed, q["index"], floor, v["wifi_floor"]))
            # x the local radio's factor (the map's fingerprints at the matched place against the query's scan)
            val = lambda x: (x["score"] * (floor + (1 - floor) * x["wifi_support"] / top) if top > 0 else
                             x["score"]) * x.get("local_radio_factor", 1.0)
            best = max(range(len(ents)), key=lambda i: (val(ents[i]) - 1e-12 * i))
            if best != 0 and val(ents[best]) > val(ents[0]) + 1e-9:
                bad += 1
                print("%s seed %s query %d: the rule picks entry %d, the engine entry 0" % (site, seed, q["index"],
                                                                                          best))
    print("checked %d verified queries: %d mismatches" % (checked, bad))
    return bad if checked else 1


def main(args):
    if args and args[0] == "--check":
        sys.exit(1 if check_engine(load(args[1:], [])) else 0)
    where = [a.split("=", 1) for a in args if "=" in a]  # KEY=VALUE: only evaluations whose config has it
    outs = [a for a in args if "=" not in a]
    data = load(outs, where)
    if not data:
        sys.exit("verify_replay: no evaluations under %s" % ", ".join(o + "/cache/evals" for o in outs))
    gate_sets = (("all branches", None), ("not when Wi-Fi is weak", "strong"), ("half weight when weak", "half"))
    sites = sorted({d[0] for d in data})
    print("| rule | applied | " + " | ".join(sites) + " | mean | worst |")
    print("|---|---|" + "---|" * (len(sites) + 2))
    for rule in RULES:
        for gate_name, gate in gate_sets if rule["kind"] != "score" else gate_sets[:1]:
            per = collections.defaultdict(list)
            for site, seed, e in data:
                ok = 0
                for q in e["queries"]:
                    v = q.get("verification") or {}
                    f = q["fused"]
                    entries = v.get("entries") or []
                    if not v.get("attempted") or not entries:
                        ok += bool(f["correct"])
                        continue
                    r = rule
                    if gate == "strong" and f["wifi_weak"]:  # a weak radio orders nothing: the highest score
                        r = {"kind": "score"}
                    elif gate == "half" and f["wifi_weak"] and rule["kind"] == "mult":
                        r = dict(rule, floor=1.0 - 0.5 * (1.0 - rule["floor"]))
                    ok += pick(entries, q["wifi_candidates"], r)["error_m"] <= RADIUS
                per[site].append(100.0 * ok / max(1, len(e["queries"])))
            means = {s: statistics.mean(per[s]) for s in sites}
            worst = min(sites, key=lambda s: means[s])
            allruns = [x for s in sites for x in per[s]]
            print("| %s | %s | %s | %.1f | %.1f (%s) |" % (rule["name"], gate_name if rule["kind"] != "score" else "-",
                                                          " | ".join("%.1f" % means[s] for s in sites),
                                                          statistics.mean(allruns), means[worst], worst))
    print("\nruns: %d (%s)" % (len(data), ", ".join("%s %s" % (d[0], d[1]) for d in data)))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
