#!/usr/bin/env python3
"""deploy/paper_summary.py: k of n seeds solved, the across-seed means with bounded intervals,
and the figures' structure."""
import importlib.util
import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

SCRIPT = sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(
    os.path.dirname(__file__), "..", "..", "deploy", "paper_summary.py")
spec = importlib.util.spec_from_file_location("paper_summary", SCRIPT)
ps = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ps)

def read(path):
    with open(path) as f:
        return f.read()


LENGTHS = [3, 8, 30, 40, 100, 400, 1000]


def write_run(out, reward, core, seed, csr_long, soc_1000, steps_per_s=1000.0):
    d = os.path.join(out, f"{reward}-{core}-s{seed}")
    os.makedirs(d)
    groups = [{"x": L, "csr": 1.0 if L <= 50 else csr_long, "csr_ci95": 0.0, "isr": 1.0,
               "soc": soc_1000 if L == 1000 else 3.0 * L} for L in LENGTHS]
    with open(os.path.join(d, "eval.json"), "w") as f:
        # srmt_eval writes {"context": ..., "groups": [...]}; runs before it, a bare list.
        json.dump(groups if seed % 2 else {"context": {"seeds": 10}, "groups": groups}, f)
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump({"agent_steps": 20000000, "agent_steps_per_s": steps_per_s}, f)


class Intervals(unittest.TestCase):
    def test_bootstrap_interval_stays_in_the_seeds_range(self):
        m, lo, hi = ps.mean_interval([0.8, 0.9, 1.0])
        self.assertAlmostEqual(m, 0.9)
        self.assertTrue(0.8 <= lo < m < hi <= 1.0, (lo, hi))
        m, lo, hi = ps.mean_interval([1.0, 1.0, 0.0])  # t would give 0.667 +- 1.434
        self.assertEqual((lo, hi), (0.0, 1.0))

    def test_one_value_has_no_interval(self):
        self.assertEqual(ps.mean_interval([0.5]), (0.5, None, None))
        self.assertEqual(ps.mean_interval([]), (None, None, None))
        self.assertEqual(ps.mean_interval([float("nan"), 0.25]), (0.25, None, None))

    def test_solved_needs_csr_095_at_every_training_length(self):
        self.assertTrue(ps.solved({3: {"csr": 1.0}, 30: {"csr": 0.95}, 100: {"csr": 0.0}}))
        self.assertFalse(ps.solved({3: {"csr": 1.0}, 30: {"csr": 0.949}}))
        self.assertIsNone(ps.solved({100: {"csr": 1.0}}))


class Sweep(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.out = os.path.join(self.tmp.name, "runs")
        for seed, (c, s) in zip([42, 43, 44], [(1.0, 3010.0), (0.8, 3020.0), (0.9, 3030.0)]):
            write_run(self.out, "sparse", "srmt", seed, c, s)
        for seed in [42, 43]:
            write_run(self.out, "sparse", "gru", seed, 0.5, 3500.0)
        write_run(self.out, "directional", "empty", 42, 0.1, 4000.0)
        os.makedirs(os.path.join(self.out, "sparse-rmt-s42"))  # started, not finished
        self.plots = os.path.join(self.tmp.name, "plots")

    def tearDown(self):
        self.tmp.cleanup()

    def run_script(self, *extra):
        return subprocess.run([sys.executable, SCRIPT, "--out", self.out, "--plots", self.plots,
                               *extra], check=True, capture_output=True, text=True).stdout

    def test_table_rows_and_intervals(self):
        text = self.run_script()
        rows = {r["reward"] + "/" + r["core"]: r
                for r in json.loads(read(os.path.join(self.plots, "summary.json")))}
        self.assertEqual(sorted(rows), ["directional/empty", "sparse/gru", "sparse/srmt"])
        srmt = rows["sparse/srmt"]
        self.assertEqual(srmt["seeds"], [42, 43, 44])
        long = srmt["CSR 100..1000"]
        self.assertAlmostEqual(long["mean"], 0.9)
        for got, want in zip(long["per_seed"], [1.0, 0.8, 0.9]):
            self.assertAlmostEqual(got, want)
        self.assertTrue(0.8 <= long["lo"] < 0.9 < long["hi"] <= 1.0, long)
        self.assertAlmostEqual(srmt["SoC L=1000"]["mean"], 3020.0)
        self.assertEqual((srmt["CSR 3..30"]["lo"], srmt["CSR 3..30"]["hi"]), (1.0, 1.0))
        self.assertEqual(rows["sparse/gru"]["CSR 100..1000"]["lo"], 0.5)
        self.assertIsNone(rows["directional/empty"]["CSR 100..1000"]["lo"])
        # Every seed has CSR 1 up to L = 50: solved on 3 of 3, Wilson [0.44, 1.00].
        self.assertEqual((srmt["solved"]["k"], srmt["solved"]["n"]), (3, 3))
        self.assertAlmostEqual(srmt["solved"]["lo"], 0.4385, places=3)
        self.assertEqual(srmt["solved"]["hi"], 1.0)
        self.assertRegex(text, r"sparse/srmt\s+3\s+1000\s+3/3 \[0\.44, 1\.00\]\s+"
                               r"1\.000 \[1\.000, 1\.000\]\s+1\.000 \[1\.000, 1\.000\]"
                               r"\s+0\.900 \[0\.800, 1\.000\]")
        self.assertIn("(1 seed)", text)
        md = read(os.path.join(self.plots, "summary.md"))
        self.assertIn("| sparse/srmt | 3 |", md)

    def test_named_runs_and_unfinished(self):
        text = self.run_script("--runs", "sparse:srmt:42", "sparse:rmt:42")
        self.assertIn("sparse/srmt", text)
        self.assertNotIn("sparse/gru", text)
        self.assertIn("not finished: 1 run(s): sparse/rmt seed 42", text)

    def test_one_figure_per_reward_and_metric(self):
        self.run_script()
        names = sorted(f for f in os.listdir(self.plots) if f.endswith(".svg"))
        self.assertEqual(names, ["directional-csr.svg", "directional-isr.svg",
                                 "directional-soc.svg", "sparse-csr.svg", "sparse-isr.svg",
                                 "sparse-soc.svg"])
        svg = read(os.path.join(self.plots, "sparse-csr.svg"))
        # Both cores drawn in both panels (linear and log axis), bands where there are 2+ seeds.
        self.assertEqual(len(re.findall(r'class="mean" data-core="srmt"', svg)), 2)
        self.assertEqual(len(re.findall(r'class="mean" data-core="gru"', svg)), 2)
        self.assertEqual(len(re.findall(r'class="band" data-core="srmt"', svg)), 2)
        self.assertIn("corridor length L (log scale)", svg)
        self.assertIn(">corridor length L<", svg)
        self.assertIn("CSR (cooperative success rate)", svg)
        self.assertRegex(svg, r'class="legend"[^>]*>SRMT \(3\)<')
        self.assertRegex(svg, r'class="legend"[^>]*>GRU \(2\)<')
        one = read(os.path.join(self.plots, "directional-csr.svg"))
        self.assertNotIn('class="band"', one)  # one seed: no interval to draw
        # Each panel's line has one point per evaluated length.
        first = re.search(r'class="mean" data-core="srmt" points="([^"]*)"', svg).group(1)
        self.assertEqual(len(first.split()), len(LENGTHS))


if __name__ == "__main__":
    unittest.main(verbosity=2)
