#!/usr/bin/env python3
"""Checks a sweep's table (OUT/LABEL/table.json and table.md) against the eval.json files it was made from, without
the sweep's own reader: top-1 recalls recounted from the queries' candidates, the other figures read from eval.json.
Usage: check_tiny.py TABLE_DIR [--selection-equals-fused]"""
import json
import os
import sys


def fail(msg):
    sys.stderr.write("check_tiny: %s\n" % msg)
    sys.exit(1)


def close(a, b, what):
    if abs(a - b) > 1e-9:
        fail("%s: table %r, eval.json %r" % (what, a, b))


def main():
    table_dir = sys.argv[1]
    selection_equals_fused = "--selection-equals-fused" in sys.argv
    table = json.load(open(os.path.join(table_dir, "table.json")))
    md = open(os.path.join(table_dir, "table.md")).read()
    runs = table["runs"]
    if len(runs) != 1:
        fail("expected one site x seed, got %d" % len(runs))
    run = runs[0]
    clean = json.load(open(run["clean_eval"]))
    noise = json.load(open(run["noise_eval"]))
    if clean["config"]["lidar_noise_var"] != 0 or abs(noise["config"]["lidar_noise_var"] - 0.015) > 1e-12 or \
            abs(noise["config"]["noise_fraction"] - 0.4) > 1e-12:
        fail("the evaluations do not use the noise protocol as asked: %r / %r" % (clean["config"], noise["config"]))
    r = clean["config"]["correct_radius_m"]
    nq = len(clean["queries"])
    if nq == 0 or nq != clean["num_queries"]:
        fail("no queries")
    # Top-1 recounted from each query's rank-1 candidates.
    lidar = sum(1 for q in clean["queries"] if q["lidar_candidates"] and q["lidar_candidates"][0]["error_m"] <= r) / nq
    wifi = sum(1 for q in clean["queries"] if q["wifi_candidates"] and q["wifi_candidates"][0]["error_m"] <= r) / nq
    fused = sum(1 for q in clean["queries"] if q["fused"]["correct"]) / nq
    lidar_n = sum(1 for q in noise["queries"] if q["lidar_candidates"] and q["lidar_candidates"][0]["error_m"] <= r)
    lidar_n /= len(noise["queries"])
    fused_n = sum(1 for q in noise["queries"] if q["fused"]["correct"]) / len(noise["queries"])
    f = run["figures"]["modes"]
    close(f["lidar"]["top1"], lidar, "LiDAR top-1")
    close(f["wifi"]["top1"], wifi, "Wi-Fi top-1")
    close(f["fused"]["top1"], fused, "fused top-1")
    close(f["lidar_noise"]["top1"], lidar_n, "LiDAR + noise top-1")
    close(f["fused_noise"]["top1"], fused_n, "fused + noise top-1")
    close(f["fused_selection_only"]["top1"], clean["modes"]["fused_selection_only"]["top1_recall"], "selection only")
    close(f["fused_noise_no_test"]["top1"], noise["modes"]["fused_no_noise_test"]["top1_recall"], "no noise test")
    close(f["fused"]["mean_error_m"], clean["modes"]["fused"]["mean_error_m"], "fused mean error")
    errs = [q["fused"]["error_m"] for q in clean["queries"]]
    close(f["fused"]["mean_error_m"], sum(errs) / len(errs), "fused mean error from the queries")
    misses = sum(1 for q in clean["queries"] if not q["fused"]["correct"])
    if run["figures"]["misses"]["count"] != misses:
        fail("misses: table %d, eval.json %d" % (run["figures"]["misses"]["count"], misses))
    if selection_equals_fused:
        close(f["fused"]["top1"], f["fused_selection_only"]["top1"], "--no-verification: fused = selection only")
    # The single site is its own mean and worst; the markdown cell says so.
    site = run["site"]
    o = table["summary"]["overall"]["fused"]
    close(o["top1"], fused, "mean fused top-1")
    if o["worst_site"] != site:
        fail("worst site %r" % o["worst_site"])
    cell = "| fused | %.1f %% / %.2f m | **%.1f %%** / %.2f m | %.1f %% / %.2f m (%s) |" % (
        100 * fused, f["fused"]["mean_error_m"], 100 * fused, f["fused"]["mean_error_m"], 100 * fused,
        f["fused"]["mean_error_m"], site)
    if cell not in md:
        fail("table.md lacks the row %r" % cell)
    close(table["summary"]["per_site"][site]["median_query_ms"], clean["timing_ms"]["median"], "median query time")
    print("check_tiny: %s, %d queries: LiDAR %.3f, Wi-Fi %.3f, fused %.3f, fused + noise %.3f: table = eval.json" % (
        site, nq, lidar, wifi, fused, fused_n))


if __name__ == "__main__":
    main()
