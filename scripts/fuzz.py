#!/usr/bin/env python3
"""radiomap's fuzzing driver (issue 15; docs/reliability.md).

  fuzz.py build DIR [--jobs N] [--launcher CCACHE]   configure DIR with Clang (Sanitize + RADIOMAP_FUZZ) and build
                                                     every fuzz target and its seed corpus
  fuzz.py smoke DIR TARGET [--runs N]               a short fixed-seed run of one target over its seeds (make test)
  fuzz.py campaign DIR [TARGET...] [--cpu-seconds S] run each target (one at a time, nice 19) until it has used S
                                                     seconds of CPU; corpus kept in DIR/corpus/<target>; writes
                                                     DIR/campaign.md and exits 1 on any crash, hang (> 5 s), memory
                                                     blow-up or sanitizer report

Every run uses -timeout=5 (wall-clock: an input that times out is run again alone, and is a hang when it takes more
than 5 s of CPU; on a loaded machine at nice 19 wall-clock time says little), -rss_limit_mb=2560 and -malloc_limit_mb=2048
(one allocation over 2 GiB is a finding: a header believed before it was checked), and leaves crashing inputs in
DIR/artifacts/.
"""
import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import time

SRC = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FLAGS = ["-timeout=5", "-rss_limit_mb=2560", "-malloc_limit_mb=2048", "-print_final_stats=1"]
SANITIZER = re.compile(r"ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer)|runtime error:")


def targets():
    text = open(os.path.join(SRC, "fuzz", "targets.cmake")).read()
    body = text[text.index("set(RADIOMAP_FUZZ_TARGETS") + len("set(RADIOMAP_FUZZ_TARGETS"):]
    return body[: body.index(")")].split()


def find_clang():
    for cxx, cc in (("clang++-14", "clang-14"), ("clang++", "clang")):
        if shutil.which(cxx) and shutil.which(cc):
            return cxx, cc
    return None, None


def cmd_build(a):
    cxx, cc = find_clang()
    if not cxx:
        print("fuzz.py: no clang++ (install clang and libclang-rt-14-dev: scripts/debian-packages.txt)")
        return 2
    args = ["cmake", "-S", SRC, "-B", a.dir, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Sanitize", "-DRADIOMAP_FUZZ=ON",
            "-DCMAKE_CXX_COMPILER=" + cxx, "-DCMAKE_C_COMPILER=" + cc, "-DRADIOMAP_BUILD_TESTS=OFF",
            "-DRADIOMAP_BUILD_BENCHMARKS=OFF", "-DRADIOMAP_BUILD_EXAMPLES=OFF"]
    if a.launcher:
        args.append("-DCMAKE_CXX_COMPILER_LAUNCHER=" + a.launcher)
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", a.dir, "--target", "fuzz_targets", "-j", str(a.jobs)], check=True)
    return 0


def env():
    e = dict(os.environ)
    e.setdefault("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=1:symbolize=1")
    e.setdefault("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
    e.pop("DISPLAY", None)
    return e


def run_fuzzer(d, target, corpus, extra, log):
    exe = os.path.join(d, "fuzz", "fuzz_" + target)
    seeds = os.path.join(d, "fuzz", "seeds", target)
    art = os.path.join(d, "artifacts")
    os.makedirs(art, exist_ok=True)
    os.makedirs(corpus, exist_ok=True)
    cmd = [exe] + FLAGS + ["-artifact_prefix=" + os.path.join(art, target + "-")] + extra + [corpus, seeds]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(log, "w") as f:
        rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=env()).returncode
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    text = open(log, errors="replace").read()
    m = re.findall(r"stat::number_of_executed_units: (\d+)", text)
    execs = int(m[-1]) if m else 0
    return rc, cpu, execs, text


def rerun_cpu(d, target, unit):
    """CPU seconds one input takes when run again alone (libFuzzer's -timeout is wall-clock time)."""
    exe = os.path.join(d, "fuzz", "fuzz_" + target)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([exe, "-timeout=60", unit], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env())
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def timeout_unit(text):
    m = re.search(r"Test unit written to (\S+)", text)
    return m.group(1) if m else None


def finding(rc, text, d=None, target=None, notes=None):
    """What a libFuzzer run reports, or None when it ended cleanly. A wall-clock timeout (a loaded machine, nice 19)
    is a hang only when the input, run again alone, takes more than 5 s of CPU; otherwise it goes into `notes`."""
    if "ERROR: libFuzzer: timeout" in text:
        unit = timeout_unit(text)
        if d and unit and os.path.exists(unit):
            cpu = rerun_cpu(d, target, unit)
            if cpu <= 5.0:
                if notes is not None:
                    notes.append("%s: wall-clock timeout, %.2f s CPU when run again (not a hang)"
                                 % (os.path.basename(unit), cpu))
                os.rename(unit, unit + ".not-a-hang")
                return None
            return "hang (%s: %.1f s CPU)" % (os.path.basename(unit), cpu)
        return "hang (> 5 s)"
    if "out-of-memory" in text:
        return "memory blow-up"
    if SANITIZER.search(text):
        return "sanitizer report"
    if "ERROR: libFuzzer: deadly signal" in text or "==ERROR" in text or rc != 0:
        return "crash (exit %d)" % rc
    return None


def cmd_smoke(a):
    import tempfile
    with tempfile.TemporaryDirectory(prefix="radiomap-fuzz-smoke-") as tmp:
        rc, cpu, execs, text = run_fuzzer(a.dir, a.target, tmp, ["-seed=1", "-runs=%d" % a.runs,
                                                                  "-max_total_time=60"],
                                          os.path.join(tmp, "log"))
    what = finding(rc, text, a.dir, a.target, [])
    print("fuzz_%s: %d runs in %.1f s CPU%s" % (a.target, execs, cpu, "" if not what else ": " + what))
    if what:
        print(text[-6000:])
        return 1
    return 0


def cmd_campaign(a):
    os.nice(19)  # a long campaign yields to everything else on the machine
    names = a.targets or targets()
    rows, failed = [], False
    for t in names:
        corpus = os.path.join(a.dir, "corpus", t)
        total_cpu, total_execs, chunk, what, notes = 0.0, 0, 0, None, []
        t0 = time.time()
        while total_cpu < a.cpu_seconds and not what:
            left = a.cpu_seconds - total_cpu
            log = os.path.join(a.dir, "logs", "%s-%03d.log" % (t, chunk))
            os.makedirs(os.path.dirname(log), exist_ok=True)
            extra = ["-max_total_time=%d" % max(10, int(min(left, 300)) + 1), "-seed=%d" % (1000 + chunk)]
            rc, cpu, execs, text = run_fuzzer(a.dir, t, corpus, extra, log)
            total_cpu += cpu
            total_execs += execs
            what = finding(rc, text, a.dir, t, notes)
            chunk += 1
            print("fuzz_%s: %.0f/%.0f s CPU, %d execs%s" % (t, total_cpu, a.cpu_seconds, total_execs,
                                                            ": " + what if what else ""), flush=True)
        corpus_n = len(os.listdir(corpus))
        extra_note = "; ".join(notes)
        rows.append((t, total_cpu, total_execs, corpus_n, time.time() - t0,
                     (what or "none") + (" (" + extra_note + ")" if extra_note else "")))
        failed = failed or bool(what)
    out = os.path.join(a.dir, "campaign.md")
    mode = "a" if os.path.exists(out) and a.append else "w"
    with open(out, mode) as f:
        if mode == "w":
            f.write("| target | CPU s | executions | corpus | wall s | findings |\n|---|---|---|---|---|---|\n")
        for r in rows:
            f.write("| fuzz_%s | %.0f | %d | %d | %.0f | %s |\n" % r)
    print(open(out).read())
    return 1 if failed else 0


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build")
    b.add_argument("dir")
    b.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    b.add_argument("--launcher", default="")
    s = sub.add_parser("smoke")
    s.add_argument("dir")
    s.add_argument("target")
    s.add_argument("--runs", type=int, default=2000)
    c = sub.add_parser("campaign")
    c.add_argument("dir")
    c.add_argument("--cpu-seconds", type=float, default=60)
    c.add_argument("--append", action="store_true", help="add rows to an existing campaign.md")
    c.add_argument("targets", nargs="*")
    a = p.parse_args()
    return {"build": cmd_build, "smoke": cmd_smoke, "campaign": cmd_campaign}[a.cmd](a)


if __name__ == "__main__":
    sys.exit(main())
