#!/usr/bin/env python3
"""The sweep's table reader (scripts/sweep.py) against eval.json contents whose means, worst sites and miss counts
were computed by hand. Usage: test_table.py SCRIPTS_DIR"""
import os
import sys
import unittest

sys.path.insert(0, sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "../../scripts"))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import sweep  # noqa: E402


def mode(top1, mean):
    return {"top1_recall": top1, "mean_error_m": mean, "median_error_m": mean / 2}


def evaluation(top1s, means, median_ms, queries):
    """An eval.json with the five modes (lidar, wifi, fused, fused_no_noise_test, fused_selection_only)."""
    names = ["lidar", "wifi", "fused", "fused_no_noise_test", "fused_selection_only"]
    return {"num_queries": len(queries), "timing_ms": {"median": median_ms},
            "config": {"correct_radius_m": 3.0},
            "modes": {n: mode(t, m) for n, t, m in zip(names, top1s, means)}, "queries": queries}


def query(correct, branch, lidar_err, wifi_err, fused_err, verified=()):
    """fused_err: the K_f errors in order; verified: indices into it that carry a verification score."""
    return {"lidar_candidates": [{"error_m": e} for e in lidar_err],
            "wifi_candidates": [{"error_m": e} for e in wifi_err],
            "fused": {"correct": correct, "branch": branch,
                      "candidates": [{"error_m": e, "verify_score": 0.5 if i in verified else -1.0}
                                     for i, e in enumerate(fused_err)]}}


class TableReader(unittest.TestCase):
    def setUp(self):
        # Site "a", seeds 1 and 2; site "b", seed 1 only. Clean and noisy evaluations.
        qa1 = [query(True, "fused", [0.5], [1.0], [0.4]),
               query(False, "lidar_only", [20.0, 2.5], [9.0], [20.0, 8.0]),  # right place in K_l only
               query(False, "union_fallback", [15.0], [2.9, 40.0], [15.0, 2.0], verified=(0, 1)),  # in K_w, K_f
               query(True, "fused", [1.0], [1.0], [1.0])]
        qa2 = [query(True, "fused", [0.5], [1.0], [0.4]), query(True, "wifi_only", [30.0], [1.0], [1.0])]
        qb1 = [query(False, "fused", [3.5], [3.01], [5.0]), query(True, "fused", [0.2], [0.3], [0.1])]
        self.runs = [
            {"site": "a", "seed": 1, "figures": sweep.run_figures(
                evaluation([0.50, 0.75, 0.50, 0.50, 0.25], [10.0, 4.0, 8.0, 8.0, 12.0], 30.0, qa1),
                evaluation([0.25, 0.75, 0.25, 0.00, 0.25], [20.0, 4.0, 14.0, 30.0, 16.0], 25.0, qa1))},
            {"site": "a", "seed": 2, "figures": sweep.run_figures(
                evaluation([0.50, 1.00, 1.00, 1.00, 0.50], [6.0, 1.0, 1.0, 1.0, 3.0], 50.0, qa2),
                evaluation([0.00, 1.00, 0.50, 0.50, 0.50], [40.0, 1.0, 2.0, 9.0, 4.0], 45.0, qa2))},
            {"site": "b", "seed": 1, "figures": sweep.run_figures(
                evaluation([0.50, 0.50, 0.50, 0.50, 0.50], [2.0, 2.5, 3.0, 3.0, 3.5], 10.0, qb1),
                evaluation([0.50, 0.50, 1.00, 0.50, 0.00], [2.0, 2.5, 0.5, 4.0, 8.0], 9.0, qb1))},
        ]
        self.s = sweep.summarize(self.runs)

    def test_per_site_means_over_seeds(self):
        a = self.s["per_site"]["a"]["modes"]
        self.assertAlmostEqual(a["lidar"]["top1"], 0.50)
        self.assertAlmostEqual(a["wifi"]["top1"], 0.875)
        self.assertAlmostEqual(a["fused"]["top1"], 0.75)
        self.assertAlmostEqual(a["fused"]["mean_error_m"], 4.5)
        self.assertAlmostEqual(a["fused"]["worst_seed_top1"], 0.50)
        self.assertAlmostEqual(a["fused_noise_no_test"]["top1"], 0.25)
        self.assertAlmostEqual(a["fused_noise_no_test"]["mean_error_m"], 19.5)
        self.assertAlmostEqual(a["lidar_noise"]["mean_error_m"], 30.0)
        self.assertEqual(self.s["per_site"]["a"]["median_query_ms"], 40.0)  # median of 30 and 50
        self.assertEqual(self.s["per_site"]["a"]["queries"], 3)  # 4 and 2 queries

    def test_overall_mean_is_over_site_seed_runs_and_worst_is_the_lowest_site(self):
        o = self.s["overall"]
        # fused: runs 0.5, 1.0, 0.5 -> mean 2/3; sites a 0.75, b 0.5 -> worst b.
        self.assertAlmostEqual(o["fused"]["top1"], 2.0 / 3.0)
        self.assertAlmostEqual(o["fused"]["mean_error_m"], 4.0)  # (8 + 1 + 3) / 3
        self.assertEqual(o["fused"]["worst_site"], "b")
        self.assertAlmostEqual(o["fused"]["worst_top1"], 0.5)
        # fused + noise: runs 0.25, 0.5, 1.0 -> 7/12; sites a 0.375, b 1.0 -> worst a.
        self.assertAlmostEqual(o["fused_noise"]["top1"], 7.0 / 12.0)
        self.assertEqual(o["fused_noise"]["worst_site"], "a")
        self.assertAlmostEqual(o["fused_noise"]["worst_mean_error_m"], 8.0)  # (14 + 2) / 2
        # selection only + noise: a 0.375, b 0.0.
        self.assertEqual(o["fused_noise_selection_only"]["worst_site"], "b")
        self.assertAlmostEqual(o["fused_noise_selection_only"]["top1"], 0.75 / 3)

    def test_misses_say_where_the_right_place_was(self):
        m = self.runs[0]["figures"]["misses"]
        self.assertEqual(m["count"], 2)
        self.assertEqual(m["branches"], {"lidar_only": 1, "union_fallback": 1})
        self.assertEqual((m["in_lidar_k"], m["in_wifi_k"], m["in_fused_k"]), (1, 1, 1))
        # qa1[1]: right place in K_l only, K_f without it -> selection; qa1[2]: in K_f, verified, outscored.
        self.assertEqual(m["lost_at"], {"retrieval": 0, "selection": 1, "verification": 1, "not_verified": 0})
        # qb1[0]: in neither list -> retrieval.
        self.assertEqual(self.runs[2]["figures"]["misses"]["lost_at"]["retrieval"], 1)
        mb = self.runs[2]["figures"]["misses"]
        self.assertEqual((mb["count"], mb["in_lidar_k"], mb["in_wifi_k"], mb["in_fused_k"]), (1, 0, 0, 0))
        self.assertEqual(self.runs[1]["figures"]["branches"], {"fused": 1, "wifi_only": 1})

    def test_markdown_cells(self):
        md = sweep.render_markdown(self.s, self.runs, ["# t"])
        self.assertIn("| fused | 75.0 % / 4.50 m | 50.0 % / 3.00 m | **66.7 %** / 4.00 m | 50.0 % / 3.00 m (b) |", md)
        # fused - best single row: a 75.0 - 87.5 = -12.5, b 50 - 50 = 0.
        self.assertIn("| fused - best single row (points) | -12.5 | +0.0 | | |", md)
        self.assertIn("| a | 1,2 | 3 | 0 | 40.0 ms | 50.0 % | fused 3, lidar_only 1, union_fallback 1, wifi_only 1 |",
                      md)
        self.assertNotIn("over every query (off the map", md)  # no query off the map: no such row
        self.assertIn("| a | 1 | 4 | 2 | lidar_only 1, union_fallback 1 | 1 / 1 / 1 | 0 / 1 / 1 / 0 |", md)
        # Right place in K_f but beyond the verified candidates: not verified.
        f = sweep.run_figures(evaluation([0, 0, 0, 0, 0], [1, 1, 1, 1, 1], 5.0,
                                         [query(False, "lidar_only", [9.0, 1.0], [9.0], [9.0, 1.0], verified=(0,))]),
                              None)
        self.assertEqual(f["misses"]["lost_at"], {"retrieval": 0, "selection": 0, "verification": 0, "not_verified": 1})

    def test_a_query_off_the_map_is_no_miss_and_is_counted(self):
        # Two queries, the second off the map (no map place within the radius): recall 1 / 1 on the map, 1 / 2 over
        # every query; the off-map one is not listed among the misses.
        off = query(False, "lidar_only", [40.0], [35.0], [40.0], verified=(0,))
        off["on_map"] = False
        ev = evaluation([1.0, 1.0, 1.0, 1.0, 1.0], [1, 1, 1, 1, 1], 5.0,
                        [query(True, "fused", [0.5], [1.0], [0.4]), off])
        ev["off_map_queries"] = 1
        for m in ev["modes"].values():
            m["top1_recall_all"] = 0.5
        runs = [{"site": "d", "seed": 1, "figures": sweep.run_figures(ev, None)}]
        self.assertEqual(runs[0]["figures"]["misses"]["count"], 0)
        s = sweep.summarize(runs)
        self.assertEqual(s["per_site"]["d"]["off_map"], 1)
        self.assertAlmostEqual(s["overall"]["fused"]["top1_all"], 0.5)
        md = sweep.render_markdown(s, runs, ["# t"])
        self.assertIn("| fused, over every query (off the map = a miss) | 50.0 % | **50.0 %** | 50.0 % (d) |", md)
        self.assertIn("| d | 1 | 2 | 1 | 5.0 ms |", md)

    def test_without_the_noise_runs_the_noise_modes_are_left_out(self):
        qa = [query(True, "fused", [0.5], [1.0], [0.4])]
        runs = [{"site": "c", "seed": 1,
                 "figures": sweep.run_figures(evaluation([1, 1, 1, 1, 1], [1, 1, 1, 1, 1], 5.0, qa), None)}]
        s = sweep.summarize(runs)
        self.assertEqual(s["modes"], ["lidar", "wifi", "fused", "fused_selection_only"])


if __name__ == "__main__":
    unittest.main()
