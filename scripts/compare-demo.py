#!/usr/bin/env python3
"""Runs `scripts/demo.sh` with a radiomap binary into a fresh folder and compares every file it writes with a
reference demo folder (for refactors that must not change any output).

    scripts/compare-demo.py REFERENCE_DEMO_DIR RADIOMAP_BINARY [--keep DIR]
    scripts/compare-demo.py REFERENCE_DEMO_DIR --against OTHER_DEMO_DIR      (compare two existing folders)

The demo writes paths into its outputs ("build/demo/corridors.store"), so it is run from a scratch folder whose
output path reads `build/demo`, like `make demo` writes it.

Every file is compared byte for byte, except the ones that legitimately contain measured time, compared with
the time masked and nothing else:
  - eval/eval.json, check/eval/eval.json: `timing_ms`, each query's `time_ms` and `stage_time_ms` removed,
    the rest compared as JSON values (exact numbers);
  - eval/table.md: the sentence's "Query time median X ms";
  - check/check.json: `measured` and `message` of the two time thresholds (max_query_time_ms,
    max_median_query_time_ms) and the values of `timing` (its keys and lengths are compared);
  - corridors.store/manifest.json: the values of `timing` (the build's stage times; their names are compared),
    so the layers' sha256 checksums and everything else are compared exactly;
  - check/junit.xml: the time="..." attributes;
  - report/index.html, report/report.json: the "Time per query (timing)" value;
  - report/report.pdf: compared as its text (pdftotext -layout) with that value masked, since the timing text
    changes the PDF's bytes; its figures are the report/images/*.png, compared byte for byte.
Exit 0 when everything matches, 1 otherwise (each difference listed).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

TIMING_VALUE = re.compile(r"median [0-9.]+ ms, max [0-9.]+ ms")


def strip_eval(text):
    d = json.loads(text)
    d.pop("timing_ms", None)
    for q in d.get("queries", []):
        q.pop("time_ms", None)
        q.pop("stage_time_ms", None)
    return d


def mask(value):
    """The shape of a value with its numbers masked: keys and lengths stay."""
    if isinstance(value, dict):
        return {k: mask(v) for k, v in value.items()}
    if isinstance(value, list):
        return [mask(v) for v in value]
    return None


def strip_check(text):
    d = json.loads(text)
    for t in d.get("thresholds", []):
        if t.get("name") in ("max_query_time_ms", "max_median_query_time_ms"):
            t.pop("measured", None)
            t.pop("message", None)
    if "timing" in d:
        d["timing"] = mask(d["timing"])
    return d


def strip_manifest(text):
    d = json.loads(text)
    if "timing" in d:
        d["timing"] = mask(d["timing"])
    return d


def normalise(rel, data):
    """The comparable form of a file: bytes, or a value with the time masked."""
    name = os.path.basename(rel)
    if name == "eval.json":
        return strip_eval(data.decode())
    if rel == "eval/table.md":
        return re.sub(r"Query time median [0-9.]+ ms", "Query time median <t> ms", data.decode())
    if rel == "check/check.json":
        return strip_check(data.decode())
    if name == "manifest.json":
        return strip_manifest(data.decode())
    if rel == "check/junit.xml":
        return re.sub(r'time="[0-9.]+"', 'time=""', data.decode())
    if rel in ("report/index.html", "report/report.json"):
        return TIMING_VALUE.sub("median <t> ms, max <t> ms", data.decode())
    return data


def pdf_text(path):
    out = subprocess.run(["pdftotext", "-layout", path, "-"], check=True, capture_output=True).stdout.decode()
    return TIMING_VALUE.sub("median <t> ms, max <t> ms", out)


def files_of(root):
    out = set()
    for d, _, fs in os.walk(root):
        for f in fs:
            out.add(os.path.relpath(os.path.join(d, f), root))
    return out


def compare(ref, new):
    a, b = files_of(ref), files_of(new)
    problems = []
    for rel in sorted(a - b):
        problems.append("missing in the new output: " + rel)
    for rel in sorted(b - a):
        problems.append("only in the new output: " + rel)
    masked = 0
    for rel in sorted(a & b):
        pa, pb = os.path.join(ref, rel), os.path.join(new, rel)
        if rel.endswith(".pdf"):
            masked += 1
            if pdf_text(pa) != pdf_text(pb):
                problems.append("differs (text, timing masked): " + rel)
            continue
        da, db = open(pa, "rb").read(), open(pb, "rb").read()
        if da == db:
            continue
        na, nb = normalise(rel, da), normalise(rel, db)
        if isinstance(na, bytes) or na != nb:
            problems.append("differs: " + rel)
        else:
            masked += 1
    return sorted(a & b), masked, problems


def run_demo(source_dir, binary, scratch):
    os.makedirs(os.path.join(scratch, "bin", "tools"))
    os.symlink(os.path.abspath(binary), os.path.join(scratch, "bin", "tools", "radiomap"))
    for d in ("examples", "scripts"):
        os.symlink(os.path.join(source_dir, d), os.path.join(scratch, d))
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    subprocess.run(["bash", "scripts/demo.sh", os.path.join(scratch, "bin"), "build/demo"], cwd=scratch, env=env,
                   check=True, stdout=subprocess.DEVNULL)
    return os.path.join(scratch, "build", "demo")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference", help="reference demo folder (the output of `make demo` before the change)")
    ap.add_argument("binary", nargs="?", help="radiomap binary to run the demo with")
    ap.add_argument("--against", help="an existing demo folder to compare instead of running the demo")
    ap.add_argument("--keep", help="run the demo in this (new, empty) folder and keep it")
    args = ap.parse_args()
    if bool(args.binary) == bool(args.against):
        ap.error("give either RADIOMAP_BINARY or --against DIR")
    source_dir = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if args.against:
        new = args.against
    else:
        scratch = args.keep or tempfile.mkdtemp(prefix="radiomap-demo-")
        os.makedirs(scratch, exist_ok=True)
        new = run_demo(source_dir, args.binary, scratch)
    common, masked, problems = compare(args.reference, new)
    for p in problems:
        print(p)
    print("%d files compared: %d byte-identical, %d identical with the time masked, %d problems (%s vs %s)" %
          (len(common), len(common) - masked, masked, len(problems), args.reference, new))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
