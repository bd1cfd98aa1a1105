#!/usr/bin/env python3
"""The real 2-D LiDAR table of docs/evaluation.md, made by the `radiomap` command itself: every log of
../shared/data/lidar2d-* through `radiomap import lidar2d` -> `radiomap build --run` -> `radiomap eval` (the logs'
own self-revisit protocol, registration off), once per engine variant. Standard library only.

    scripts/real2d.py [--data ../shared/data] [--out build/real2d] [--radiomap build/tools/radiomap]
                      [--variant LABEL=EVAL_ARGS ...] [--logs intel,freiburg-079,infinite-corridor]

Per log and variant: the `lidar` mode's top-1 (the descriptor's K_l alone) and the `fused` mode's (the engine's
LiDAR-only answer, K_l verified by scan matching), within 3 m, and the default engine's ratio to the range-histogram
K_l. Built-in variants: `default` (no arguments), `histogram` and `scancontext` (`--extractor NAME`); --variant adds
others (e.g. `--variant vk10="--verify-k 10"`). Imports, stores and evaluations are cached under OUT by their
arguments (published by renaming a temporary sibling); a rebuilt radiomap is not noticed: delete OUT/evals.
freiburg-079 is evaluated on every 4th query frame (`--stride 4`), as in the docs.
"""
import argparse
import hashlib
import json
import os
import shlex
import shutil
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LOGS = {"intel": 1, "freiburg-079": 4, "infinite-corridor": 1}  # log -> eval stride


def cached(final, make):
    if os.path.isdir(final):
        return False
    tmp = final + ".tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(os.path.dirname(final), exist_ok=True)
    make(tmp)
    os.rename(tmp, final)
    return True


def run(cmd):
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit("real2d: %s failed (exit %d): %s" % (" ".join(map(shlex.quote, cmd)), p.returncode,
                                                      p.stderr.strip()[-2000:]))
    return time.time() - t0


def main():
    ap = argparse.ArgumentParser(prog="scripts/real2d.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", default=os.path.join(os.path.dirname(REPO), "shared", "data"))
    ap.add_argument("--out", default=os.path.join(REPO, "build", "real2d"))
    ap.add_argument("--radiomap", default=os.environ.get("RADIOMAP_EXE", os.path.join(REPO, "build/tools/radiomap")))
    ap.add_argument("--variant", action="append", default=[], help="LABEL=EVAL_ARGS (repeatable)")
    ap.add_argument("--logs", default=",".join(LOGS))
    ap.add_argument("--only", action="store_true", help="run only the --variant ones")
    opt = ap.parse_args()
    variants = [] if opt.only else [("default", ""), ("histogram", "--extractor histogram"),
                                    ("scancontext", "--extractor scancontext")]
    for v in opt.variant:
        label, _, args = v.partition("=")
        variants.append((label, args))
    rows = {}
    for log in opt.logs.split(","):
        src = os.path.join(opt.data, "lidar2d-" + log)
        if not os.path.isdir(src):
            sys.exit("real2d: %s is missing" % src)
        runs = os.path.join(opt.out, "runs", log)
        if cached(runs, lambda t: run([opt.radiomap, "-q", "import", "lidar2d", src, "--out", t])):
            sys.stderr.write("real2d: %s imported\n" % log)
        store = os.path.join(opt.out, "stores", log)
        if cached(store, lambda t: run([opt.radiomap, "-q", "build", "--run", runs, "--out", t])):
            sys.stderr.write("real2d: %s built\n" % log)
        rows[log] = {}
        for label, args in variants:
            key = hashlib.sha1(args.encode()).hexdigest()[:10]
            ev = os.path.join(opt.out, "evals", "%s-%s" % (log, key))
            cmd = [opt.radiomap, "-q", "eval", store, "--queries", runs, "--no-registration",
                   "--stride", str(LOGS.get(log, 1))] + shlex.split(args)
            t0 = time.time()
            if cached(ev, lambda t: run(cmd + ["--out", t])):
                sys.stderr.write("real2d: %s %s evaluated in %.0f s\n" % (log, label, time.time() - t0))
            e = json.load(open(os.path.join(ev, "eval.json")))
            rows[log][label] = {m: e["modes"][m]["top1_recall"] for m in ("lidar", "fused")}
            rows[log][label]["queries"] = e["num_queries"]
            rows[log][label]["median_ms"] = e["timing_ms"]["median"]
    pct = lambda x: "%.2f %%" % (100 * x)
    head = "| log (queries) | " + " | ".join("%s K_l | %s engine" % (l, l) for l, _ in variants)
    if not opt.only:
        head += " | engine / histogram K_l"
    print(head + " |")
    print("|---|" + "---|---|" * len(variants) + ("---|" if not opt.only else ""))
    for log, r in rows.items():
        cells = [pct(r[l]["lidar"]) + " | " + pct(r[l]["fused"]) for l, _ in variants]
        line = "| %s (%d) | %s" % (log, r[variants[0][0]]["queries"], " | ".join(cells))
        if not opt.only:
            line += " | %.2f" % (r["default"]["fused"] / max(1e-9, r["histogram"]["lidar"]))
        print(line + " |")
    print("\nvariants: " + "; ".join("%s = `%s`" % (l, a or "(defaults)") for l, a in variants))
    print("median query [ms] (%s): " % variants[0][0] + ", ".join(
        "%s %.0f" % (l, r[variants[0][0]]["median_ms"]) for l, r in rows.items()))


if __name__ == "__main__":
    main()
