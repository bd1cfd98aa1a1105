#!/usr/bin/env python3
"""Side-by-side heatmap benchmark: `radiomap render heatmap` (the whole command: start, open the store, free space,
interpolation, drawing, PNG) against the peer's interpolation alone (python-wifi-survey-heatmap's method, scipy
Rbf(function="linear") on the same cells: rbf_heatmap.py beside this file), the rows of BENCHMARKS.md
"Heatmaps vs the Rbf peer".

    heatmap_side_by_side.py RADIOMAP_EXE OUT_DIR [--rounds 5] [--corridors STORE] [--mine STORE] [--rows ROWS]

The peer needs no source of its own: its method is one scipy call (Debian: apt install python3-scipy; --python or
$PEER_PYTHON names the interpreter that has it, default /usr/bin/python3). None of the peer's code is here;
rbf_heatmap.py is ours.

Each store is first copied to OUT_DIR/stores/ (radiomap caches its free-space grid inside the store on first use;
the originals are never written). Per row (site, resolution):
  1. one `radiomap render heatmap` with --no-cache (the grid computed, nothing cached), then one that computes and
     caches it ("first use"); its sidecar gives the grid geometry the peer evaluates on;
  2. ROUNDS rounds, each: radiomap (cache warm), radiomap --no-cache, the peer's Rbf evaluated in blocks of 64
     rows (one round of rbf_heatmap.py: Rbf construction + evaluation, its CSV reading excluded; faster than the
     peer itself) and, where it fits in half the available memory, the peer as it runs (python-wifi-survey-heatmap
     evaluates the whole meshgrid in one call: cells x samples x 8 bytes, 4.4 GB on the corridors at 0.1 m), the
     order rotating every round;
  3. medians; ratio = peer median / radiomap median (> 1: radiomap faster). Peak RSS from /usr/bin/time -f %M.
Rows: corridors 0.25, corridors 0.1, mine 0.1 (side by side); mine 0.05 (radiomap alone: the peer would evaluate
38 M cells x 215 samples). --rows picks some, e.g. --rows corridors:0.1,mine:0.05 (":radiomap" = no peer).
Prints a markdown table and writes OUT_DIR/heatmap.json.
"""
import argparse
import glob
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def default_store(site):
    hits = sorted(glob.glob("/work/sweep/base/cache/stores/%s-*-seed1-*/store" % site))
    return hits[0] if hits else None


def timed(cmd):
    """Wall time [s] of cmd, its peak RSS [KiB] and stdout."""
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-f", "%M"] + cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr))
    rss = int(p.stderr.strip().splitlines()[-1])
    return wall, rss, p.stdout


def count_fingerprints(path):
    with open(path) as f:
        return len({line.split(",", 1)[0] for line in f if line[:1].isdigit()})


def mem_available():
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    return 0


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("radiomap")
    ap.add_argument("out")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--corridors", default=default_store("corridors"))
    ap.add_argument("--mine", default=default_store("mine"))
    ap.add_argument("--rows", default="corridors:0.25,corridors:0.1,mine:0.1,mine:0.05:radiomap")
    ap.add_argument("--python", default=os.environ.get("PEER_PYTHON", "/usr/bin/python3"),
                    help="the Python with numpy and scipy that runs the peer (default $PEER_PYTHON or /usr/bin/python3)")
    a = ap.parse_args()
    os.makedirs(os.path.join(a.out, "stores"), exist_ok=True)
    stores = {}
    for site in ("corridors", "mine"):
        src = getattr(a, site)
        if src is None:
            continue
        dst = os.path.join(a.out, "stores", site + ".store")
        if os.path.exists(dst):
            shutil.rmtree(dst)
        shutil.copytree(src, dst)
        stores[site] = (src, dst)

    results = {"load_start": loadavg(), "radiomap": os.path.abspath(a.radiomap), "rounds": a.rounds, "rows": []}
    print("load average at the start: %s; %d rounds" % (results["load_start"], a.rounds), flush=True)
    results["startup_s"] = statistics.median(timed([a.radiomap, "--version"])[0] for _ in range(a.rounds))
    for spec in a.rows.split(","):
        parts = spec.split(":")
        site, res = parts[0], parts[1]
        with_peer = len(parts) < 3
        if site not in stores:
            sys.exit("no store for %s (give --%s)" % (site, site))
        src, store = stores[site]
        png = os.path.join(a.out, "%s_%s.png" % (site, res))
        base = [a.radiomap, "-q", "render", "heatmap", store, "--resolution", res, "--out", png]
        nocache = base + ["--no-cache"]
        uncached_wall, _, _ = timed(nocache)
        first_wall, first_rss, _ = timed(base)
        with open(png[:-4] + ".json") as f:
            g = json.load(f)["free_space"]["grid"]
        width, height = g["size_cells"]
        peer = [a.python, os.path.join(HERE, "rbf_heatmap.py"), os.path.join(store, "fingerprints.csv"),
                repr(g["origin_m"][0]), repr(g["origin_m"][1]), repr(g["resolution_m"]), str(width), str(height),
                "--rounds", "1"]
        samples = count_fingerprints(os.path.join(store, "fingerprints.csv"))
        whole_fits = with_peer and 1.5 * width * height * samples * 8 < 0.5 * mem_available()  # peak: 1.0x measured
        peer_whole = peer + ["--chunk-rows", str(height)]
        times = {"radiomap": [], "radiomap_no_cache": [], "peer": [], "peer_whole": []}
        rss = {"radiomap": [], "radiomap_no_cache": [], "peer": [], "peer_whole": []}
        for r in range(a.rounds):
            order = (["radiomap", "radiomap_no_cache"] + (["peer"] if with_peer else []) +
                     (["peer_whole"] if whole_fits else []))
            order = order[r % len(order):] + order[:r % len(order)]
            for what in order:
                if what in ("peer", "peer_whole"):
                    _, kb, out = timed(peer if what == "peer" else peer_whole)
                    times[what].append(json.loads(out)["median_s"])
                else:
                    wall, kb, _ = timed(base if what == "radiomap" else nocache)
                    times[what].append(wall)
                rss[what].append(kb)
        row = {"site": site, "store": src, "resolution_m": float(res), "grid": g,
               "cells": width * height, "first_use_s": first_wall, "first_use_rss_kib": first_rss,
               "single_no_cache_s": uncached_wall, "times_s": times, "peak_rss_kib": rss,
               "median_s": {k: statistics.median(v) for k, v in times.items() if v}}
        row["samples"] = samples
        if with_peer:
            row["ratio"] = row["median_s"]["peer"] / row["median_s"]["radiomap"]
            row["ratio_no_cache"] = row["median_s"]["peer"] / row["median_s"]["radiomap_no_cache"]
        if whole_fits:
            row["ratio_whole"] = row["median_s"]["peer_whole"] / row["median_s"]["radiomap"]
        results["rows"].append(row)
        print(json.dumps({k: row[k] for k in ("site", "resolution_m", "cells", "median_s") if k in row}), flush=True)
    results["load_end"] = loadavg()

    print("\nload average: %s at the start, %s at the end; medians of %d interleaved rounds" %
          (results["load_start"], results["load_end"], a.rounds))
    print("\nstart-up alone (`radiomap --version`): median %.3f s" % results["startup_s"])
    print("\n| row | cells x samples | radiomap (cached grid) | radiomap --no-cache | peer Rbf, blocks of 64 rows "
          "| ratio | ratio, --no-cache | peer Rbf as it runs (whole meshgrid) | ratio | radiomap peak RSS "
          "| peer peak RSS (blocks / whole) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    mib = lambda v: "%.0f MiB" % (max(v) / 1024.0) if v else "-"
    for row in results["rows"]:
        m = row["median_s"]
        peer, whole = m.get("peer"), m.get("peer_whole")
        print("| %s %.2f m | %d x %d | %.3f s | %.3f s | %s | %s | %s | %s | %s | %s | %s / %s |" % (
            row["site"], row["resolution_m"], row["cells"], row["samples"], m["radiomap"], m["radiomap_no_cache"],
            "%.2f s" % peer if peer else "-", "%.1f" % row["ratio"] if peer else "-",
            "%.1f" % row["ratio_no_cache"] if peer else "-", "%.2f s" % whole if whole else "-",
            "%.1f" % row["ratio_whole"] if whole else "-", mib(row["peak_rss_kib"]["radiomap"]),
            mib(row["peak_rss_kib"]["peer"]), mib(row["peak_rss_kib"]["peer_whole"])))
    with open(os.path.join(a.out, "heatmap.json"), "w") as f:
        json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
