#!/usr/bin/env python3
"""radiomap sweep: every example site x seeds through simulate -> build -> eval, clean and with the noise protocol,
summarised in one table (per site and mode: top-1 recall and mean error; per mode: the mean over sites x seeds and
the worst site; per site: the median query time). Standard library only.

    scripts/sweep.py [--sites NAMES|FILES] [--seeds 1,2,3] [--out DIR] [--eval-args "--extractor scancontext"]
                     [--build-args "..."] [--lidar-stride K] [--eval-stride N] [--jobs 2] [--label NAME]

Simulated surveys are cached by (site file bytes, seed, LiDAR stride) and stores by (survey, build args), so that
engine variants (--eval-args) reuse them: only `radiomap eval` runs again. Evaluations are cached too, by (store,
eval args, eval stride, noise). The cache does not notice a rebuilt `radiomap`: after changing the simulator or the
builder, pass --fresh (or delete OUT/cache). Per-site LiDAR and query strides come from examples/sites/sweep.json
(--settings) unless given. Progress goes to stderr; the table to stdout and to OUT/<label>/table.md and table.json.
Layout of OUT and the table: docs/evaluation.md ("The sweep").
"""
import argparse
import concurrent.futures
import hashlib
import json
import os
import shlex
import shutil
import statistics
import subprocess
import sys
import threading
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (key, label, which evaluation, mode in eval.json)
MODES = [
    ("lidar", "LiDAR", "clean", "lidar"),
    ("wifi", "Wi-Fi", "clean", "wifi"),
    ("fused", "fused", "clean", "fused"),
    ("fused_selection_only", "fused, selection only", "clean", "fused_selection_only"),
    ("lidar_noise", "LiDAR + noise", "noise", "lidar"),
    ("fused_noise", "fused + noise", "noise", "fused"),
    ("fused_noise_no_test", "fused + noise, no noise test", "noise", "fused_no_noise_test"),
    ("fused_noise_selection_only", "fused + noise, selection only", "noise", "fused_selection_only"),
]


class SweepError(Exception):
    pass


# ---------------------------------------------------------------------------------------------------------------
# The table (pure functions of eval.json contents: tests/sweep/ checks them against hand-computed values).

def within(candidates, radius):
    """True when one of the candidates (dicts with error_m) is within radius of the ground truth."""
    return any(c.get("error_m", float("inf")) <= radius for c in candidates)


def run_figures(clean, noise):
    """The figures of one site x seed: per mode top-1 recall [0, 1] and mean error [m], the median query time,
    and how the fused misses of the clean evaluation happened."""
    out = {"modes": {}, "queries": clean["num_queries"], "median_query_ms": clean["timing_ms"]["median"],
           "off_map": clean.get("off_map_queries", 0)}
    for key, _, which, mode in MODES:
        ev = clean if which == "clean" else noise
        if ev is None:
            continue
        m = ev["modes"][mode]
        out["modes"][key] = {"top1": m["top1_recall"], "top1_all": m.get("top1_recall_all", m["top1_recall"]),
                             "mean_error_m": m["mean_error_m"], "median_error_m": m["median_error_m"]}
    radius = clean["config"]["correct_radius_m"]
    lk, wk = clean["config"].get("lidar_k", 10), clean["config"].get("wifi_k", 10)
    branches = {}
    misses = {"count": 0, "branches": {}, "in_lidar_k": 0, "in_wifi_k": 0, "in_fused_k": 0,
              "lost_at": {"retrieval": 0, "selection": 0, "verification": 0, "not_verified": 0}}
    for q in clean["queries"]:
        f = q["fused"]
        branches[f["branch"]] = branches.get(f["branch"], 0) + 1
        if f["correct"] or not q.get("on_map", True):  # off the map: no right answer, not a miss (eval.hpp)
            continue
        misses["count"] += 1
        misses["branches"][f["branch"]] = misses["branches"].get(f["branch"], 0) + 1
        misses["in_lidar_k"] += within(q["lidar_candidates"], radius)
        misses["in_wifi_k"] += within(q["wifi_candidates"], radius)
        misses["in_fused_k"] += within(f["candidates"], radius)
        # The stage that lost the right place: neither top list held it (retrieval), the selection left it out of
        # K_f (selection), or it was in K_f but not first: scan-matched and outscored (verification) or ranked
        # beyond the candidates the verification looks at (not_verified).
        right = [c for c in f["candidates"] if c.get("error_m", float("inf")) <= radius]
        if not within(q["lidar_candidates"][:lk], radius) and not within(q["wifi_candidates"][:wk], radius):
            misses["lost_at"]["retrieval"] += 1
        elif not right:
            misses["lost_at"]["selection"] += 1
        elif any(c.get("verify_score", -1.0) >= 0 for c in right):
            misses["lost_at"]["verification"] += 1
        else:
            misses["lost_at"]["not_verified"] += 1
    out["branches"] = branches
    out["misses"] = misses
    return out


def summarize(runs):
    """runs: list of {"site", "seed", "figures": run_figures(...)}. Returns per-site means over seeds, and per mode
    the mean over all site x seed runs and the worst site (lowest mean top-1 over its seeds)."""
    sites = sorted({r["site"] for r in runs})
    modes = [m[0] for m in MODES if all(m[0] in r["figures"]["modes"] for r in runs)]
    per_site = {}
    for s in sites:
        rs = sorted((r for r in runs if r["site"] == s), key=lambda r: r["seed"])
        entry = {"seeds": [r["seed"] for r in rs], "modes": {},
                 "queries": statistics.mean(r["figures"]["queries"] for r in rs),
                 "median_query_ms": statistics.median(r["figures"]["median_query_ms"] for r in rs),
                 "off_map": sum(r["figures"].get("off_map", 0) for r in rs), "branches": {}}
        for r in rs:
            for b, n in r["figures"]["branches"].items():
                entry["branches"][b] = entry["branches"].get(b, 0) + n
        for m in modes:
            entry["modes"][m] = {
                "top1": statistics.mean(r["figures"]["modes"][m]["top1"] for r in rs),
                "top1_all": statistics.mean(r["figures"]["modes"][m].get("top1_all", r["figures"]["modes"][m]["top1"])
                                            for r in rs),
                "mean_error_m": statistics.mean(r["figures"]["modes"][m]["mean_error_m"] for r in rs),
                "worst_seed_top1": min(r["figures"]["modes"][m]["top1"] for r in rs),
            }
        per_site[s] = entry
    overall = {}
    for m in modes:
        worst = min(sites, key=lambda s: (per_site[s]["modes"][m]["top1"], s))
        overall[m] = {
            "top1": statistics.mean(r["figures"]["modes"][m]["top1"] for r in runs),
            "top1_all": statistics.mean(r["figures"]["modes"][m].get("top1_all", r["figures"]["modes"][m]["top1"])
                                        for r in runs),
            "mean_error_m": statistics.mean(r["figures"]["modes"][m]["mean_error_m"] for r in runs),
            "worst_site": worst,
            "worst_top1": per_site[worst]["modes"][m]["top1"],
            "worst_mean_error_m": per_site[worst]["modes"][m]["mean_error_m"],
        }
    return {"sites": sites, "modes": modes, "per_site": per_site, "overall": overall}


def pct(v):
    return "%.1f %%" % (100.0 * v)


def render_markdown(summary, runs, header_lines):
    labels = {m[0]: m[1] for m in MODES}
    sites, modes, ps, ov = summary["sites"], summary["modes"], summary["per_site"], summary["overall"]
    o = []
    o += header_lines
    o.append("")
    o.append("Top-1 recall / mean error of the rank-1 place, each site the mean over its seeds; `mean` is over all "
             "sites x seeds, `worst` the site with the lowest mean top-1. Recall is over the queries on the map (a map "
             "place within the radius of the truth); the queries off the map are counted in the errors and in the "
             "`over every query` row (radiomap eval's top1_recall_all), and listed per site below.")
    o.append("")
    o.append("| mode | " + " | ".join(sites) + " | mean | worst |")
    o.append("|---" * (len(sites) + 3) + "|")
    for m in modes:
        cells = ["%s / %.2f m" % (pct(ps[s]["modes"][m]["top1"]), ps[s]["modes"][m]["mean_error_m"]) for s in sites]
        cells.append("**%s** / %.2f m" % (pct(ov[m]["top1"]), ov[m]["mean_error_m"]))
        cells.append("%s / %.2f m (%s)" % (pct(ov[m]["worst_top1"]), ov[m]["worst_mean_error_m"], ov[m]["worst_site"]))
        o.append("| %s | %s |" % (labels[m], " | ".join(cells)))
    if all(m in modes for m in ("fused", "lidar", "wifi")):
        cells = []
        for s in sites:
            d = ps[s]["modes"]
            cells.append("%+.1f" % (100.0 * (d["fused"]["top1"] - max(d["lidar"]["top1"], d["wifi"]["top1"]))))
        o.append("| fused - best single row (points) | " + " | ".join(cells) + " | | |")
    if "fused" in modes and any(ps[s]["off_map"] for s in sites):
        cells = [pct(ps[s]["modes"]["fused"]["top1_all"]) for s in sites]
        worst = min(sites, key=lambda s: (ps[s]["modes"]["fused"]["top1_all"], s))
        cells.append("**%s**" % pct(ov["fused"]["top1_all"]))
        cells.append("%s (%s)" % (pct(ps[worst]["modes"]["fused"]["top1_all"]), worst))
        o.append("| fused, over every query (off the map = a miss) | " + " | ".join(cells) + " |")
    o.append("")
    o.append("| site | seeds | queries (mean) | off the map (all seeds) | median query | fused top-1, worst seed | "
             "branches (clean, all seeds) |")
    o.append("|---|---|---|---|---|---|---|")
    for s in sites:
        e = ps[s]
        worst = pct(e["modes"]["fused"]["worst_seed_top1"]) if "fused" in e["modes"] else "-"
        br = ", ".join("%s %d" % (b, n) for b, n in sorted(e["branches"].items()))
        o.append("| %s | %s | %.0f | %d | %.1f ms | %s | %s |" % (
            s, ",".join(str(x) for x in e["seeds"]), e["queries"], e["off_map"], e["median_query_ms"], worst, br))
    o.append("")
    o.append("Per site and seed, top-1 recall:")
    o.append("")
    o.append("| site | seed | " + " | ".join(labels[m] for m in modes) + " |")
    o.append("|---|---" + "|---" * len(modes) + "|")
    for r in sorted(runs, key=lambda r: (r["site"], r["seed"])):
        o.append("| %s | %d | %s |" % (r["site"], r["seed"],
                                       " | ".join(pct(r["figures"]["modes"][m]["top1"]) for m in modes)))
    o.append("")
    o.append("Fused misses of the clean evaluation (queries on the map): the branch taken, whether a right place "
             "(within the radius) was among the LiDAR candidates (K_l), the Wi-Fi candidates (K_w) or the selection "
             "(K_f), and the stage that lost it (retrieval: in neither the first lidar_k nor the first wifi_k; "
             "selection: left out of K_f; verification: in K_f, scan-matched and outscored; not verified: in K_f "
             "beyond the verified ones):")
    o.append("")
    o.append("| site | seed | queries | misses | branches of the misses | right place in K_l / K_w / K_f | lost at: "
             "retrieval / selection / verification / not verified |")
    o.append("|---|---|---|---|---|---|---|")
    for r in sorted(runs, key=lambda r: (r["site"], r["seed"])):
        mi = r["figures"]["misses"]
        br = ", ".join("%s %d" % (b, n) for b, n in sorted(mi["branches"].items())) or "-"
        la = mi.get("lost_at", {})
        o.append("| %s | %d | %d | %d | %s | %d / %d / %d | %s |" % (
            r["site"], r["seed"], r["figures"]["queries"], mi["count"], br, mi["in_lidar_k"], mi["in_wifi_k"],
            mi["in_fused_k"], " / ".join(str(la.get(k, 0)) for k in ("retrieval", "selection", "verification",
                                                                      "not_verified"))))
    return "\n".join(o) + "\n"


# ---------------------------------------------------------------------------------------------------------------
# Running the pipeline with caches.

def short_hash(*parts):
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else str(p).encode())
        h.update(b"\0")
    return h.hexdigest()[:10]


class Progress:
    def __init__(self, total):
        self.total, self.done, self.lock, self.start = total, 0, threading.Lock(), time.time()

    def say(self, msg):
        with self.lock:
            sys.stderr.write("sweep [%4.0f s] %s\n" % (time.time() - self.start, msg))
            sys.stderr.flush()

    def finished(self, msg):
        with self.lock:
            self.done += 1
        self.say("[%d/%d] %s" % (self.done, self.total, msg))


def run_cmd(cmd, log_path):
    """Runs cmd, its stdout and stderr to log_path; returns its CPU seconds (user + system); raises SweepError
    with the log's tail on failure."""
    with open(log_path, "w") as log:
        log.write("$ " + " ".join(shlex.quote(c) for c in cmd) + "\n")
        log.flush()
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = rc = os.waitstatus_to_exitcode(status)
    if rc != 0:
        with open(log_path) as f:
            tail = f.read()[-2000:]
        raise SweepError("command failed (exit %d): %s\n%s" % (rc, " ".join(shlex.quote(c) for c in cmd), tail))
    return usage.ru_utime + usage.ru_stime


def cached(final, make, fresh):
    """Produces the directory `final` with make(tmp) unless it exists; publishes it by renaming a temporary
    sibling (a half-made item is never taken for a cached one). Returns (wall seconds, CPU seconds, cached?)."""
    if os.path.isdir(final) and not fresh:
        return 0.0, 0.0, True
    parent = os.path.dirname(final)
    os.makedirs(parent, exist_ok=True)
    tmp = os.path.join(parent, ".%s.tmp-%d" % (os.path.basename(final), os.getpid()))
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    t0 = time.time()
    try:
        cpu = make(tmp)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if os.path.isdir(final):
        shutil.rmtree(final)
    os.rename(tmp, final)
    return time.time() - t0, cpu, False


def site_runs(path):
    with open(path, "rb") as f:
        data = f.read()
    j = json.loads(data)
    runs = [r["name"] for r in j["runs"]]
    if len(runs) < 2:
        raise SweepError("%s: a sweep needs a map run and a query run (the site has %d run)" % (path, len(runs)))
    return j["name"], data, runs[0], runs[1]


def one_site_seed(job, opt, progress):
    """simulate -> build -> eval clean -> eval noise for one site x seed; returns the two eval.json contents."""
    name, data, map_run, query_run = job["name"], job["data"], job["map_run"], job["query_run"]
    seed, ls, es = job["seed"], job["lidar_stride"], job["eval_stride"]
    exe = opt.radiomap
    survey_key = "%s-%s-seed%d-ls%d" % (name, short_hash(data), seed, ls)
    survey = os.path.join(opt.out, "cache", "surveys", survey_key)
    tag = "%s seed %d" % (name, seed)

    def simulate(tmp):
        return run_cmd([exe, "-q", "simulate", job["path"], "--out", os.path.join(tmp, "survey"), "--seed",
                        str(seed), "--lidar-stride", str(ls), "--threads", "1", "--runs", map_run + "," + query_run],
                       os.path.join(tmp, "simulate.log"))

    progress.say("%s: simulate (LiDAR stride %d)" % (tag, ls))
    cost = {}
    dt, cpu, hit = cached(survey, simulate, opt.fresh)
    cost["simulate"] = [dt, cpu]
    progress.say("%s: simulate %s" % (tag, "cached" if hit else "done in %.0f s (CPU %.0f s)" % (dt, cpu)))
    build_args = shlex.split(opt.build_args)
    store_key = "%s-b%s" % (survey_key, short_hash(*build_args))
    store_dir = os.path.join(opt.out, "cache", "stores", store_key)
    mr = os.path.join(survey, "survey", map_run)

    def build(tmp):
        return run_cmd([exe, "-q", "build", "--trajectory", os.path.join(mr, "trajectory_estimate.tum"),
                        "--scans", os.path.join(mr, "lidar"), "--wifi", os.path.join(mr, "wifi.log"), "--out",
                        os.path.join(tmp, "store")] + build_args, os.path.join(tmp, "build.log"))

    dt, cpu, hit = cached(store_dir, build, opt.fresh)
    cost["build"] = [dt, cpu]
    progress.say("%s: build %s" % (tag, "cached" if hit else "done in %.0f s (CPU %.0f s)" % (dt, cpu)))
    eval_args = shlex.split(opt.eval_args)
    results = {}
    # The top-1 figures come from the selection and the verification; registration (GICP) only refines the pose
    # after them and costs most of a query's time, so the sweep skips it unless asked (--registration).
    variants = [("clean", [] if opt.registration else ["--no-registration"])]
    if not opt.no_noise:
        variants.append(("noise", ["--lidar-noise", str(opt.noise[0]), "--noise-fraction", str(opt.noise[1]),
                                   "--no-registration"]))
    for which, extra in variants:
        key = "%s-e%s-%s" % (store_key, short_hash(es, *(eval_args + extra)), which)
        ev_dir = os.path.join(opt.out, "cache", "evals", key)

        def evaluate(tmp, extra=extra):
            return run_cmd([exe, "-q", "eval", os.path.join(store_dir, "store"), "--queries",
                            os.path.join(survey, "survey", query_run), "--stride", str(es), "--out", tmp]
                           + extra + eval_args, os.path.join(tmp, "eval.log"))

        dt, cpu, hit = cached(ev_dir, evaluate, opt.fresh or opt.fresh_evals)
        cost["eval_" + which] = [dt, cpu]
        with open(os.path.join(ev_dir, "eval.json")) as f:
            results[which] = json.load(f)
        results[which + "_path"] = os.path.join(ev_dir, "eval.json")
        progress.say("%s: eval %s %s" % (tag, which, "cached" if hit else "done in %.0f s (CPU %.0f s)" % (dt, cpu)))
    progress.finished(tag)
    results["cost"] = cost
    return results


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="scripts/sweep.py", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="Example: scripts/sweep.py --eval-args \"--extractor scancontext\" --label sc")
    ap.add_argument("--radiomap", default=os.environ.get("RADIOMAP_EXE", os.path.join(REPO, "build/tools/radiomap")),
                    help="the radiomap executable (default: $RADIOMAP_EXE or build/tools/radiomap)")
    ap.add_argument("--sites", default="", help="comma-separated site names of examples/sites/ or site files "
                                                 "(default: every examples/sites/*.json)")
    ap.add_argument("--seeds", default="1,2,3", help="comma-separated simulation seeds (default 1,2,3)")
    ap.add_argument("--out", default=os.path.join(REPO, "build/sweep"), help="output and cache folder")
    ap.add_argument("--eval-args", default="", help="extra arguments for both `radiomap eval` runs (the engine "
                                                    "variant), e.g. \"--extractor scancontext --verify-k 10\"")
    ap.add_argument("--build-args", default="", help="extra arguments for `radiomap build` (part of the store's "
                                                     "cache key)")
    ap.add_argument("--lidar-stride", type=int, default=0, help="simulate every K-th LiDAR frame, all sites "
                                                                 "(default: per site, --settings)")
    ap.add_argument("--eval-stride", type=int, default=0, help="every N-th Wi-Fi scan of the query run is a query, "
                                                                "all sites (default: per site, --settings)")
    ap.add_argument("--settings", default=os.path.join(REPO, "examples/sites/sweep.json"),
                    help="per-site LiDAR and query strides (JSON)")
    ap.add_argument("--noise", default="0.015,0.4", help="VARIANCE,FRACTION of the noise protocol (default "
                                                          "0.015,0.4)")
    ap.add_argument("--no-noise", action="store_true", help="skip the evaluations with the noise protocol")
    ap.add_argument("--registration", action="store_true", help="run the registration (GICP) in the clean "
                                                                 "evaluations too: no top-1 figure changes, the "
                                                                 "query times then include it (default: skipped)")
    ap.add_argument("--jobs", type=int, default=2, help="site x seed chains run at once (default 2: each runs on one "
                                                        "core)")
    ap.add_argument("--label", default="", help="name of this engine variant: the table goes to OUT/LABEL/ "
                                                "(default: 'default' without --eval-args, else a hash of them)")
    ap.add_argument("--fresh", action="store_true", help="redo everything, ignoring cached surveys, stores, evals")
    ap.add_argument("--fresh-evals", action="store_true", help="redo the evaluations only (e.g. after rebuilding "
                                                              "radiomap with engine changes)")
    opt = ap.parse_args(argv)
    try:
        var, frac = (float(x) for x in opt.noise.split(","))
    except ValueError:
        ap.error("--noise: expected VARIANCE,FRACTION, e.g. 0.015,0.4")
    opt.noise = (var, frac)
    try:
        opt.seeds = [int(s) for s in opt.seeds.split(",") if s != ""]
    except ValueError:
        ap.error("--seeds: expected comma-separated integers")
    if not opt.seeds:
        ap.error("--seeds: at least one seed")
    if opt.jobs < 1 or opt.lidar_stride < 0 or opt.eval_stride < 0:
        ap.error("--jobs must be >= 1 and the strides >= 1")
    if not opt.label:
        opt.label = "default" if not opt.eval_args.strip() else "eval-" + short_hash(*shlex.split(opt.eval_args))
    opt.out = os.path.abspath(opt.out)
    opt.radiomap = os.path.abspath(opt.radiomap)
    return opt


def site_files(spec):
    base = os.path.join(REPO, "examples", "sites")
    if not spec:
        return [os.path.join(base, f) for f in sorted(os.listdir(base)) if f.endswith(".json") and f != "sweep.json"]
    out = []
    for s in spec.split(","):
        s = s.strip()
        if not s:
            continue
        path = s if (s.endswith(".json") or os.sep in s) else os.path.join(base, s + ".json")
        if not os.path.isfile(path):
            raise SweepError("no site file %s" % path)
        out.append(os.path.abspath(path))
    return out


def main(argv):
    opt = parse_args(argv)
    if not os.access(opt.radiomap, os.X_OK):
        raise SweepError("%s: not an executable (build it: cmake --build build --target radiomap, or give "
                         "--radiomap)" % opt.radiomap)
    settings = {}
    if os.path.isfile(opt.settings):
        with open(opt.settings) as f:
            settings = json.load(f).get("sites", {})
    jobs = []
    for path in site_files(opt.sites):
        name, data, map_run, query_run = site_runs(path)
        st = settings.get(name, {})
        for seed in opt.seeds:
            jobs.append({"name": name, "path": path, "data": data, "map_run": map_run, "query_run": query_run, "seed": seed,
                         "lidar_stride": opt.lidar_stride or int(st.get("lidar_stride", 5)),
                         "eval_stride": opt.eval_stride or int(st.get("eval_stride", 1))})
    # The heaviest chains first (settings' "weight", measured seconds of one chain), so that the last ones to
    # finish are short and neither core idles long at the end; the table does not depend on the order.
    jobs.sort(key=lambda j: (-float(settings.get(j["name"], {}).get("weight", 0)), j["name"], j["seed"]))
    if len({j["name"] for j in jobs}) != len({(j["name"], j["data"]) for j in jobs}):
        raise SweepError("two different site files have the same name")
    progress = Progress(len(jobs))
    progress.say("%d sites x %d seeds = %d runs, %d at a time, into %s" % (
        len({j["name"] for j in jobs}), len(opt.seeds), len(jobs), opt.jobs, opt.out))
    t0 = time.time()
    runs = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=opt.jobs) as pool:
        futures = {pool.submit(one_site_seed, j, opt, progress): j for j in jobs}
        try:
            for fut in concurrent.futures.as_completed(futures):
                j = futures[fut]
                res = fut.result()
                runs.append({"site": j["name"], "seed": j["seed"], "lidar_stride": j["lidar_stride"],
                             "eval_stride": j["eval_stride"], "clean_eval": res["clean_path"],
                             "noise_eval": res.get("noise_path"), "cost_s": res["cost"],
                             "figures": run_figures(res["clean"], res.get("noise"))})
        except BaseException:
            for f in futures:
                f.cancel()
            raise
    elapsed = time.time() - t0
    summary = summarize(runs)
    strides = ", ".join("%s %d/%d" % (s, next(r["lidar_stride"] for r in runs if r["site"] == s),
                                      next(r["eval_stride"] for r in runs if r["site"] == s))
                        for s in summary["sites"])
    header = ["# radiomap sweep: %s" % opt.label, "",
              "    scripts/sweep.py " + " ".join(shlex.quote(a) for a in argv), "",
              "Engine arguments: `%s`. Build arguments: `%s`. Seeds %s. Correct within %.1f m. Noise protocol: "
              "variance %g on %.0f %% of the queries. Registration (GICP) %s. LiDAR / query stride per site: %s." % (
                  opt.eval_args or "(defaults)", opt.build_args or "(defaults)", ",".join(str(s) for s in opt.seeds),
                  json.load(open(runs[0]["clean_eval"]))["config"]["correct_radius_m"], opt.noise[0],
                  100 * opt.noise[1], "in the clean evaluations only (--registration)" if opt.registration else
                  "skipped (it does not change a top-1 figure; query times without it)", strides)]
    steps = {}
    for r in runs:
        for k, (wall, cpu) in r["cost_s"].items():
            w0, c0 = steps.get(k, (0.0, 0.0))
            steps[k] = (w0 + wall, c0 + cpu)
    header.append("")
    header.append("Cost: %.0f s wall, %d at a time; per step over all runs, wall / CPU seconds (0 = cached): %s; "
                  "load average at the end %s." % (
                      elapsed, opt.jobs, ", ".join("%s %.0f / %.0f" % (k, w, c) for k, (w, c) in sorted(steps.items())),
                      " / ".join("%.1f" % x for x in os.getloadavg())))
    md = render_markdown(summary, runs, header)
    out_dir = os.path.join(opt.out, opt.label)
    os.makedirs(out_dir, exist_ok=True)
    table = {"format": "radiomap-sweep v1", "label": opt.label, "eval_args": opt.eval_args,
             "build_args": opt.build_args, "seeds": opt.seeds, "noise": list(opt.noise),
             "wall_s": elapsed,
             "runs": sorted(({k: r[k] for k in ("site", "seed", "lidar_stride", "eval_stride", "clean_eval",
                                                 "noise_eval", "cost_s", "figures")} for r in runs),
                            key=lambda r: (r["site"], r["seed"])),
             "summary": summary}
    for fname, text in (("table.md", md), ("table.json", json.dumps(table, indent=1, sort_keys=True) + "\n")):
        tmp = os.path.join(out_dir, "." + fname + ".tmp")
        with open(tmp, "w") as f:
            f.write(text)
        os.rename(tmp, os.path.join(out_dir, fname))
    sys.stdout.write(md)
    progress.say("finished in %.0f s: %s" % (elapsed, os.path.join(out_dir, "table.md")))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except SweepError as e:
        sys.stderr.write("sweep: %s\n" % e)
        sys.exit(1)
    except KeyboardInterrupt:
        sys.exit(130)
