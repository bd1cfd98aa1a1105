#!/usr/bin/env python3
"""The heatmap peer: python-wifi-survey-heatmap's interpolation, scipy.interpolate.Rbf(x, y, z, function="linear")
evaluated on a regular grid, on a radiomap store's fingerprints (strongest RSSI per fingerprint, the value of
`radiomap render heatmap`'s default mode). Our code (it imports scipy; none of the peer's code is here).

    rbf_heatmap.py FINGERPRINTS_CSV ORIGIN_X ORIGIN_Y RESOLUTION WIDTH HEIGHT [--rounds R] [--chunk-rows N]

The grid is the one `radiomap render heatmap` drew (its sidecar JSON's geometry), so both interpolate the same
samples onto the same cells. The grid is evaluated in blocks of --chunk-rows rows (the peer itself evaluates the
whole meshgrid at once, which needs width x height x samples x 8 bytes: 3.6 GB on the corridors at 0.1 m, more than
this machine has on the mine); blocks bound the memory and make the evaluation faster, not slower (1.5-6x on
the corridors, BENCHMARKS.md: --chunk-rows HEIGHT runs the peer's own whole-meshgrid call). Prints one JSON object:
the time of each round [s] (Rbf construction + evaluation; reading the CSV excluded) and their median.
"""
import csv
import json
import sys
import time

import numpy as np
from scipy.interpolate import Rbf


def strongest_per_fingerprint(path):
    best = {}
    pos = {}
    with open(path, newline="") as f:
        rows = (line for line in f if not line.startswith("#"))
        for r in csv.DictReader(rows):
            k = int(r["fingerprint"])
            pos[k] = (float(r["x_m"]), float(r["y_m"]))
            best[k] = max(best.get(k, -1000), int(r["rssi_dbm"]))
    keys = sorted(best)
    x = np.array([pos[k][0] for k in keys])
    y = np.array([pos[k][1] for k in keys])
    z = np.array([float(best[k]) for k in keys])
    return x, y, z


def main(argv):
    if len(argv) < 7:
        print(__doc__, file=sys.stderr)
        return 2
    path = argv[1]
    ox, oy, res = float(argv[2]), float(argv[3]), float(argv[4])
    w, h = int(argv[5]), int(argv[6])
    rounds, chunk = 5, 64
    i = 7
    while i < len(argv):
        if argv[i] == "--rounds":
            rounds = int(argv[i + 1])
            i += 2
        elif argv[i] == "--chunk-rows":
            chunk = int(argv[i + 1])
            i += 2
        else:
            print("unknown option " + argv[i], file=sys.stderr)
            return 2
    x, y, z = strongest_per_fingerprint(path)
    xs = ox + (np.arange(w) + 0.5) * res
    times = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        rbf = Rbf(x, y, z, function="linear")
        out = np.empty((h, w))
        for j0 in range(0, h, chunk):
            j1 = min(h, j0 + chunk)
            ys = oy + (np.arange(j0, j1) + 0.5) * res
            gx, gy = np.meshgrid(xs, ys)
            out[j0:j1] = rbf(gx, gy)
        times.append(time.perf_counter() - t0)
    print(json.dumps({"samples": int(len(z)), "cells": w * h, "width": w, "height": h, "resolution": res,
                      "times_s": times, "median_s": float(np.median(times)),
                      "checksum": float(np.nansum(out))}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
