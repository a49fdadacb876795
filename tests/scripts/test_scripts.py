#!/usr/bin/env python3
"""Tests of the Python helpers in scripts/ whose output the docs quote.

Run: python3 tests/scripts/test_scripts.py [SeedTable|JoinDatasets|CompareRecords ...]
Each test runs the script with subprocess (sys.executable) on synthetic inputs in a temporary
folder and checks what it prints against values computed here independently.
"""
import importlib.util
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest
from fractions import Fraction
from statistics import NormalDist

SCRIPTS = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
sys.path.insert(0, SCRIPTS)  # a script imported below finds its sibling modules, as when it runs


def run_script(name, *args, cwd=None):
    """(exit code, stdout, stderr) of scripts/name run with args."""
    p = subprocess.run([sys.executable, os.path.join(SCRIPTS, name), *map(str, args)],
                       capture_output=True, text=True, cwd=cwd, timeout=60)
    return p.returncode, p.stdout, p.stderr


def load_script(name):
    """scripts/name imported as a module (its main() does not run)."""
    spec = importlib.util.spec_from_file_location(name[:-3], os.path.join(SCRIPTS, name))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def record(seed, success, failure=None, planner="classical", tips="tape", bag="flat", **extra):
    """A trials.jsonl record with the fields outcome.cpp's to_json writes."""
    r = {"planner": planner, "tips": tips, "bag": bag, "seed": seed, "fidelity": "pinch",
         "success": success, "failure": failure or ("none" if success else "missed"),
         "grasp": {"p_WG": [0.01 * seed, 0.0, 0.02], "theta": 0.5}, "decide_time_s": 1.0 + seed,
         "landed_on": "crease", "wall_time_s": 20.0 + seed,
         "details": {"cpu_s": 15.5, "execute_cpu_s": 12.0, "execute_wall_s": 12.9, "frames": 33,
                     "landed_on": "crease", "reachability": {"replaced": False, "wall_s": 0.008},
                     "transitions": [{"from": "idle", "to": "open", "t_s": 0.0}]}}
    r.update(extra)
    return r


def write_jsonl(path, records):
    with open(path, "w") as f:
        for r in records:
            f.write(json.dumps(r) + "\n")
        f.write("\n")  # a blank line, which every script skips
    return path


def wilson_reference(k, n):
    """The Wilson score interval at 95 %, from its closed form, z from the normal quantile."""
    z = NormalDist().inv_cdf(0.975)
    p = k / n
    centre = (k + z * z / 2) / (n + z * z)
    half = z * math.sqrt(n) / (n + z * z) * math.sqrt(p * (1 - p) + z * z / (4 * n))
    return centre - half, centre + half


def sign_test_reference(a, b):
    """Exact two-sided sign test: both tails of Binomial(a + b, 1/2), summed term by term."""
    n = a + b
    pmf = [Fraction(math.comb(n, i), 2 ** n) for i in range(n + 1)]
    k = min(a, b)
    tail = sum(pmf[:k + 1])
    other = sum(pmf[n - k:])  # the other tail, equal by symmetry
    return float(min(Fraction(1), tail + other)) if a != b else 1.0


class TempDirCase(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="clearbag_scripts_test_")
        self.addCleanup(shutil.rmtree, self.tmp, ignore_errors=True)

    def path(self, *parts):
        return os.path.join(self.tmp, *parts)


class SeedTable(TempDirCase):
    ROW = re.compile(r"^\| (\S+) \| (\S+) \| (\S+) \| (\S+) \| (\d+) / (\d+) \| (.*?) \| (.*?) \| (\d+) \| (.*) \|$")
    PAIR = re.compile(r"^(\S+) (\S+): (\S+) \((\S+)\) vs (\S+) \((\S+)\) on (\d+) seeds: only the first (\d+), "
                      r"only the second (\d+), sign test p = (\S+)$")

    def table(self, *args):
        rc, out, err = run_script("seed_table.py", *args)
        self.assertEqual(rc, 0, err)
        rows, pairs = {}, []
        for line in out.splitlines():
            m = self.ROW.match(line)
            if m:
                g = m.groups()
                rows[g[:4]] = {"k": int(g[4]), "n": int(g[5]), "rate": g[6], "ci": g[7],
                               "unstable": int(g[8]), "modes": g[9]}
            m = self.PAIR.match(line)
            if m:
                pairs.append(m.groups())
        return rows, pairs, out

    def test_wilson_interval_matches_closed_form(self):
        mod = load_script("seed_table.py")
        for k, n in [(20, 100), (0, 12), (12, 12), (14, 50), (1, 3), (191, 200)]:
            lo, hi = mod.wilson(k, n)
            ref_lo, ref_hi = wilson_reference(k, n)
            self.assertAlmostEqual(lo, max(0.0, ref_lo), places=5, msg=f"{k}/{n}")
            self.assertAlmostEqual(hi, min(1.0, ref_hi), places=5, msg=f"{k}/{n}")
        # Published values for 20/100 (Newcombe 1998 style tables): 0.1333-0.2888.
        lo, hi = mod.wilson(20, 100)
        self.assertAlmostEqual(lo, 0.1333, delta=1e-4)
        self.assertAlmostEqual(hi, 0.2888, delta=1e-4)
        self.assertEqual(mod.wilson(0, 0), (0.0, 0.0))

    def test_table_row_prints_wilson_interval_of_successes(self):
        # 20 of 100: Wilson 13-29 %, where the Wald interval would round to 12-28 %.
        recs = [record(s, s < 20) for s in range(100)]
        rows, _, _ = self.table("A=" + write_jsonl(self.path("a.jsonl"), recs))
        row = rows[("A", "classical", "tape", "flat")]
        self.assertEqual((row["k"], row["n"]), (20, 100))
        self.assertEqual(row["rate"], "20 %")
        lo, hi = wilson_reference(20, 100)
        self.assertEqual(row["ci"], f"{100 * lo:.0f}-{100 * hi:.0f} %")
        self.assertEqual(row["ci"], "13-29 %")
        self.assertEqual(row["modes"], "missed 80")

    def test_sign_test_matches_summed_binomial(self):
        mod = load_script("seed_table.py")
        for a, b in [(25, 11), (11, 25), (13, 4), (17, 7), (24, 11), (0, 5), (3, 3), (0, 0), (48, 0)]:
            self.assertAlmostEqual(mod.sign_test(a, b), sign_test_reference(a, b), places=12, msg=f"{a} vs {b}")
        self.assertAlmostEqual(mod.sign_test(25, 11), 0.0288, places=4)
        # Numbers the docs quote: 13 vs 4 -> 0.049, 24 vs 11 -> 0.041.
        self.assertEqual(f"{mod.sign_test(13, 4):.2g}", "0.049")
        self.assertEqual(f"{mod.sign_test(24, 11):.2g}", "0.041")

    def paired_records(self):
        """Row A against row B (same tips and bag): 25 seeds where only A succeeds, 11 where only B
        does, 6 both, 8 neither; plus seeds that must not count: unstable in one row, or absent from one."""
        a, b = [], []
        seed = 0
        for only_a, only_b, both, neither in [(25, 0, 0, 0), (0, 11, 0, 0), (0, 0, 6, 0), (0, 0, 0, 8)]:
            for _ in range(only_a + only_b + both + neither):
                a.append(record(seed, bool(only_a or both)))
                b.append(record(seed, bool(only_b or both)))
                seed += 1
        # 50..52: A succeeds, B unstable; 53: A unstable, B succeeds. Left out of the pairing.
        for s in (50, 51, 52):
            a.append(record(s, True))
            b.append(record(s, False, "unstable"))
        a.append(record(53, False, "unstable"))
        b.append(record(53, True))
        # 54..56: A only (absent from B); 57: B only.
        for s in (54, 55, 56):
            a.append(record(s, True))
        b.append(record(57, False))
        return a, b

    def test_paired_counts_only_seeds_present_and_stable_in_both(self):
        a, b = self.paired_records()
        rows, pairs, _ = self.table("--paired", "A=" + write_jsonl(self.path("a.jsonl"), a),
                                    "B=" + write_jsonl(self.path("b.jsonl"), b))
        self.assertEqual(len(pairs), 1, pairs)
        tips, bag, na, pa, nb, pb, seeds, only_a, only_b, p = pairs[0]
        self.assertEqual((tips, bag, na, pa, nb, pb), ("tape", "flat", "A", "classical", "B", "classical"))
        self.assertEqual(int(seeds), 25 + 11 + 6 + 8)
        self.assertEqual((int(only_a), int(only_b)), (25, 11))
        self.assertEqual(p, f"{sign_test_reference(25, 11):.3g}")
        self.assertAlmostEqual(float(p), 0.0288, places=4)
        # The rows themselves count every stable record of their own: A 25 + 6 + 3 + 3 = 37
        # successes of 50 + 3 + 3 = 56 (seed 53 unstable); B 11 + 6 + 1 = 18 of 50 + 2 = 52.
        ra, rb = rows[("A", "classical", "tape", "flat")], rows[("B", "classical", "tape", "flat")]
        self.assertEqual((ra["k"], ra["n"], ra["unstable"]), (37, 56, 1))
        self.assertEqual((rb["k"], rb["n"], rb["unstable"]), (18, 52, 3))

    def test_unstable_trials_reported_apart_not_as_trials_or_failures(self):
        recs = [record(s, s < 14) for s in range(49)] + [record(49, False, "unstable")]
        recs[20]["failure"] = "timeout"
        rows, _, _ = self.table("A=" + write_jsonl(self.path("a.jsonl"), recs))
        row = rows[("A", "classical", "tape", "flat")]
        self.assertEqual((row["k"], row["n"], row["unstable"]), (14, 49, 1))
        self.assertEqual(row["modes"], "missed 34, timeout 1")
        lo, hi = wilson_reference(14, 49)
        self.assertEqual(row["rate"], f"{100 * 14 / 49:.0f} %")
        self.assertEqual(row["ci"], f"{100 * lo:.0f}-{100 * hi:.0f} %")

    def test_row_of_only_unstable_trials_prints_without_a_rate(self):
        recs = [record(s, False, "unstable") for s in range(3)]
        rows, _, _ = self.table("A=" + write_jsonl(self.path("a.jsonl"), recs))
        row = rows[("A", "classical", "tape", "flat")]
        self.assertEqual((row["k"], row["n"], row["unstable"], row["rate"], row["ci"], row["modes"]),
                         (0, 0, 3, "-", "-", "-"))

    def test_seeds_option_restricts_rows(self):
        recs = [record(s, s % 2 == 0) for s in range(100)]
        recs += [record(s, True, bag="crumpled") for s in range(60, 70)]  # a row wholly outside 0-49
        path = write_jsonl(self.path("a.jsonl"), recs)
        rows, _, _ = self.table("A=" + path)
        self.assertEqual(rows[("A", "classical", "tape", "flat")]["n"], 100)
        self.assertIn(("A", "classical", "tape", "crumpled"), rows)
        rows, _, _ = self.table("--seeds", "10-19", "A=" + path)
        self.assertEqual(list(rows), [("A", "classical", "tape", "flat")])
        row = rows[("A", "classical", "tape", "flat")]
        self.assertEqual((row["k"], row["n"]), (5, 10))  # 10..19 inclusive, even seeds succeed
        rows, _, _ = self.table("--seeds", "0-49", "A=" + path)
        self.assertEqual((rows[("A", "classical", "tape", "flat")]["k"], rows[("A", "classical", "tape", "flat")]["n"]),
                         (25, 50))

    def test_paired_compares_only_rows_of_same_tips_and_bag(self):
        a = [record(s, True) for s in range(5)] + [record(s, True, bag="crumpled") for s in range(5)]
        b = [record(s, False, planner="border") for s in range(5)]
        b += [record(s, False, tips="rubber") for s in range(5)]  # the same bag, other tips
        rows, pairs, _ = self.table("--paired", "A=" + write_jsonl(self.path("a.jsonl"), a),
                                    "B=" + write_jsonl(self.path("b.jsonl"), b))
        self.assertEqual(len(rows), 4)
        self.assertEqual([(p[0], p[1], p[2], p[4]) for p in pairs], [("tape", "flat", "A", "B")])
        self.assertEqual(pairs[0][6:9], ("5", "5", "0"))
        self.assertEqual(pairs[0][9], f"{sign_test_reference(5, 0):.3g}")

    def test_without_paired_prints_no_sign_tests(self):
        a, b = self.paired_records()
        _, pairs, out = self.table("A=" + write_jsonl(self.path("a.jsonl"), a), "B=" + write_jsonl(self.path("b.jsonl"), b))
        self.assertEqual(pairs, [])
        self.assertNotIn("sign test", out)

    def ranges_worlds(self):
        """Two worlds, border and classical on tape + flat: border 9/12 and 6/12, classical 3/12
        and 4/12 (plus one unstable border trial in world W2, counted in neither)."""
        worlds = []
        for name, k_border, k_classical in [("W1", 9, 3), ("W2", 6, 4)]:
            recs = [record(s, s < k_border, planner="border") for s in range(12)]
            recs += [record(s, s < k_classical) for s in range(12)]
            if name == "W2":
                recs.append(record(12, False, "unstable", planner="border"))
            worlds.append(f"{name}=" + write_jsonl(self.path(f"{name}.jsonl"), recs))
        return worlds

    def test_ranges_give_each_planners_rates_across_the_worlds_and_their_span(self):
        rc, out, err = run_script("seed_table.py", "--ranges", *self.ranges_worlds())
        self.assertEqual(rc, 0, err)
        self.assertIn("| planner | tips | bag | W1 | W2 | range |", out)
        # 9/12 = 75 %, 6/12 = 50 %; 3/12 = 25 %, 4/12 = 33 %.
        self.assertIn("| border | tape | flat | 9 / 12 | 6 / 12 | 50-75 % |", out)
        self.assertIn("| classical | tape | flat | 3 / 12 | 4 / 12 | 25-33 % |", out)
        # Margins per world: 75 - 25 = 50, 50 - 33.3 = 16.7: the least is 17 points; 50 > 33.
        self.assertIn("tape flat: border over classical: least margin 17 points across 2 worlds; "
                      "ranges apart: yes", out)

    def test_ranges_that_overlap_are_not_apart(self):
        worlds = self.ranges_worlds()
        recs = [record(s, s < 7, planner="border") for s in range(12)]
        recs += [record(s, s < 8) for s in range(12)]
        worlds.append("W3=" + write_jsonl(self.path("W3.jsonl"), recs))
        rc, out, err = run_script("seed_table.py", "--ranges", *worlds)
        self.assertEqual(rc, 0, err)
        # In W3 classical (8/12) is above border (7/12): the least margin is negative.
        self.assertIn("| border | tape | flat | 9 / 12 | 6 / 12 | 7 / 12 | 50-75 % |", out)
        self.assertIn("border over classical: least margin -8 points across 3 worlds; ranges apart: no", out)

    def test_a_world_given_with_several_files_is_one_column(self):
        border = [record(s, s < 9, planner="border") for s in range(12)]
        classical = [record(s, s < 3) for s in range(12)]
        rc, out, err = run_script("seed_table.py", "--ranges",
                                  "W1=" + write_jsonl(self.path("b.jsonl"), border),
                                  "W1=" + write_jsonl(self.path("c.jsonl"), classical))
        self.assertEqual(rc, 0, err)
        self.assertIn("| planner | tips | bag | W1 | range |", out)
        self.assertIn("| border | tape | flat | 9 / 12 | 75-75 % |", out)
        self.assertIn("| classical | tape | flat | 3 / 12 | 25-25 % |", out)

    def test_region_table_reproduces_the_ranges_the_docs_quote(self):
        # scripts/region_table.sh over the committed sweeps (results/): the rows and margins of
        # docs/design/trial_fit.md and the README.
        p = subprocess.run(["bash", os.path.join(SCRIPTS, "region_table.sh")], capture_output=True,
                           text=True, timeout=60)
        self.assertEqual(p.returncode, 0, p.stderr)
        for row in ["| border | tape | crumpled | 8 / 12 | 8 / 12 | 8 / 12 | 67-67 % |",
                    "| classical | tape | crumpled | 4 / 12 | 4 / 12 | 4 / 12 | 33-33 % |",
                    "| border | tape | flat | 8 / 12 | 8 / 12 | 8 / 12 | 67-67 % |",
                    "| classical | tape | flat | 2 / 12 | 2 / 12 | 2 / 12 | 17-17 % |",
                    "| learned | tape | flat | 2 / 12 | 2 / 12 | 3 / 12 | 17-25 % |"]:
            self.assertIn(row, p.stdout)
        for bag, margin in (("crumpled", 33), ("flat", 50)):
            self.assertIn(f"tape {bag}: border over classical: least margin {margin} points across 3 "
                          "worlds; ranges apart: yes", p.stdout)

    def test_no_inputs_exits_with_usage(self):
        rc, _, err = run_script("seed_table.py", "--paired")
        self.assertNotEqual(rc, 0)
        self.assertIn("Usage", err)


def labels_json(seed, bag, candidates):
    """labels_K.json as sim_dataset.cpp writes it; candidates: [(source, outcome, landed_on, ball_held)]."""
    tried = [{"source": s, "p_WG": [0.0, 0.0, 0.02], "theta_rad": 0.1, "landed_on": l, "outcome": o,
              "ball_held": bh, "lifted_fraction": 1.0 if o == "success" else 0.0} for s, o, l, bh in candidates]
    ranked = [{"u_px": 30.0, "v_px": 18.0, "theta_deg": 10.0, "source": c["source"], "landed_on": c["landed_on"],
               "ball_held": c["ball_held"], "lifted_fraction": c["lifted_fraction"]}
              for c in tried if c["outcome"] == "success"]
    return {"seed": seed, "bag": bag, "tips": "tape", "planner": "classical", "verified_by": "scripted pinch",
            "candidates": tried, "labels_ranked": ranked,
            "status": "ok" if ranked else "no candidate succeeded: no session written"}


class JoinDatasets(TempDirCase):
    # Each sample: (seed, bag, candidates); a sample with a success gets a session's npy files.
    FOLDER1 = [
        (0, "flat", [("planner:0", "success", "crease", False), ("planner:1", "missed", "flat", False),
                     ("crease", "success", "crease", False)]),
        (1, "crumpled", [("planner:0", "missed", "flat", False), ("crease", "missed", "crease", False)]),
        (2, "flat", [("planner:0", "missed", "edge", False), ("crease", "success", "edge", False)]),
        (3, "crumpled", None),  # unstable while settling: labels without candidates
    ]
    FOLDER2 = [
        (100, "flat", [("planner:0", "success", "flat", False), ("crease", "success", "crease", False)]),
        (101, "crumpled", [("planner:0", "success", "ball", True), ("planner:1", "missed", "edge", False),
                           ("planner:2", "success", "edge", False), ("crease", "missed", "crease", False)]),
    ]

    def make_folder(self, name, samples, unfinished=True, full_frames=True):
        folder = self.path(name)
        os.makedirs(folder)
        for k, (seed, bag, cands) in enumerate(samples):
            if cands is None:
                j = {"seed": seed, "bag": bag, "tips": "tape", "planner": "classical",
                     "status": "unstable while settling: runaway"}
            else:
                j = labels_json(seed, bag, cands)
                if j["labels_ranked"]:
                    for stem in ("rgb_frames", "depth_frames", "grasp_targets"):
                        with open(os.path.join(folder, f"{stem}_{k}.npy"), "wb") as f:
                            f.write(f"{stem} seed {seed}".encode())
                    if full_frames:
                        with open(os.path.join(folder, f"full_{k}.png"), "wb") as f:
                            f.write(f"full seed {seed}".encode())
            with open(os.path.join(folder, f"labels_{k}.json"), "w") as f:
                json.dump(j, f, indent=2)
        if unfinished:  # a sample cut off before its labels: its files must not be taken
            k = len(samples)
            for stem in ("rgb_frames", "depth_frames", "grasp_targets"):
                with open(os.path.join(folder, f"{stem}_{k}.npy"), "wb") as f:
                    f.write(b"unfinished")
        with open(os.path.join(folder, "progress.txt"), "w") as f:
            f.write("not a sample\n")
        return folder

    def join(self, *folders, out="joined"):
        out = self.path(out)
        rc, stdout, err = run_script("join_datasets.py", out, *folders)
        return rc, stdout, err, out

    def test_samples_renumbered_contiguously_without_loss_or_duplicates(self):
        f1 = self.make_folder("a", self.FOLDER1)
        f2 = self.make_folder("b", self.FOLDER2, full_frames=False)
        rc, out, err, joined = self.join(f1, f2)
        self.assertEqual(rc, 0, err)
        files = sorted(os.listdir(joined))
        ks = sorted(int(m.group(1)) for m in (re.match(r"labels_(\d+)\.json$", n) for n in files) if m)
        self.assertEqual(ks, list(range(len(self.FOLDER1) + len(self.FOLDER2))))
        seeds = [json.load(open(os.path.join(joined, f"labels_{k}.json")))["seed"] for k in ks]
        self.assertEqual(seeds, [s[0] for s in self.FOLDER1 + self.FOLDER2])  # in order, each once
        # Each sample's files moved with it, with their bytes.
        expected = set()
        for k, (seed, bag, cands) in enumerate(self.FOLDER1 + self.FOLDER2):
            j = json.load(open(os.path.join(joined, f"labels_{k}.json")))
            self.assertEqual(j["bag"], bag)
            expected.add(f"labels_{k}.json")
            if cands and any(o == "success" for _, o, _, _ in cands):
                stems = ["rgb_frames", "depth_frames", "grasp_targets"]
                for stem in stems:
                    name = f"{stem}_{k}.npy"
                    expected.add(name)
                    with open(os.path.join(joined, name), "rb") as f:
                        self.assertEqual(f.read(), f"{stem} seed {seed}".encode(), name)
                if k < len(self.FOLDER1):
                    expected.add(f"full_{k}.png")
                    with open(os.path.join(joined, f"full_{k}.png"), "rb") as f:
                        self.assertEqual(f.read(), f"full seed {seed}".encode())
        self.assertEqual(set(files), expected)  # nothing else: no unfinished sample, no progress.txt
        self.assertIn(f"{f1}: 4 samples as 0..3", out)
        self.assertIn(f"{f2}: 2 samples as 4..5", out)

    def test_printed_label_counts_match_the_inputs(self):
        f1 = self.make_folder("a", self.FOLDER1)
        f2 = self.make_folder("b", self.FOLDER2)
        rc, out, err, joined = self.join(f1, f2)
        self.assertEqual(rc, 0, err)
        # Independently: the best label is the first successful candidate.
        samples = self.FOLDER1 + self.FOLDER2
        best, ball, tried, won, verified = {}, 0, {}, {}, 0
        for seed, bag, cands in samples:
            wins = [c for c in cands or [] if c[1] == "success"]
            if wins:
                verified += 1
                best[(bag, wins[0][2])] = best.get((bag, wins[0][2]), 0) + 1
                ball += wins[0][3]
            for source, outcome, _, _ in cands or []:
                src = source.split(":")[0]
                tried[src] = tried.get(src, 0) + 1
                won[src] = won.get(src, 0) + (outcome == "success")
        self.assertEqual((verified, ball), (4, 1))
        self.assertEqual(tried, {"planner": 8, "crease": 5})
        self.assertEqual(won, {"planner": 4, "crease": 3})
        self.assertIn(f"{joined}: 6 samples, {verified} with a verified label (a session each)", out)
        self.assertIn("best labels on crumpled bags, by landing: ball 1", out)
        self.assertIn("best labels on flat bags, by landing: crease 1, edge 1, flat 1", out)
        self.assertIn(f"best labels that held the bag through the ball: {ball}", out)
        self.assertIn("crease candidates: 3 of 5 succeeded", out)
        self.assertIn("planner candidates: 4 of 8 succeeded", out)
        for (bag, spot), n in best.items():
            line = next(l for l in out.splitlines() if l.startswith(f"best labels on {bag} bags"))
            self.assertIn(f"{spot} {n}", line)
        # The verified count equals the sessions (rgb_frames_K.npy) in the joined folder.
        self.assertEqual(sum(n.startswith("rgb_frames_") for n in os.listdir(joined)), verified)

    def test_folder_without_finished_samples_keeps_numbering(self):
        f1 = self.make_folder("a", self.FOLDER1)
        empty = self.make_folder("empty", [])  # only an unfinished sample 0
        f2 = self.make_folder("b", self.FOLDER2)
        rc, out, err, joined = self.join(f1, empty, f2)
        self.assertEqual(rc, 0, err)
        self.assertIn(f"{empty}: 0 samples", out)
        self.assertIn(f"{f2}: 2 samples as 4..5", out)
        ks = sorted(int(n[7:-5]) for n in os.listdir(joined) if n.startswith("labels_"))
        self.assertEqual(ks, list(range(6)))

    def test_existing_out_is_refused(self):
        f1 = self.make_folder("a", self.FOLDER1)
        os.makedirs(self.path("joined"))
        rc, _, err, joined = self.join(f1)
        self.assertNotEqual(rc, 0)
        self.assertIn("exists already", err)
        self.assertEqual(os.listdir(joined), [])

    def test_overlapping_seeds_are_refused_before_anything_is_written(self):
        f1 = self.make_folder("a", self.FOLDER1)
        f2 = self.make_folder("b", self.FOLDER1[1:2])  # seed 1 again
        rc, _, err, joined = self.join(f1, f2)
        self.assertNotEqual(rc, 0)
        self.assertIn("seed 1 is already in an earlier folder", err)
        self.assertFalse(os.path.exists(joined))  # no half-joined folder to trip the next run

    def test_missing_folder_is_refused(self):
        rc, _, err, joined = self.join(self.path("nope"))
        self.assertNotEqual(rc, 0)
        self.assertIn("not a folder", err)
        self.assertFalse(os.path.exists(joined))


class CompareRecords(TempDirCase):
    def records(self):
        return [record(s, s % 3 == 0, bag=bag) for bag in ("flat", "crumpled") for s in range(6)]

    def compare(self, a, b, *args):
        pa = write_jsonl(self.path("a.jsonl"), a)
        pb = write_jsonl(self.path("b.jsonl"), b)
        return run_script("compare_records.py", pa, pb, *args)

    def test_equal_files_exit_zero_and_report_all_equal(self):
        a = self.records()
        rc, out, err = self.compare(a, list(reversed(a)))  # matched by trial, not by line
        self.assertEqual(rc, 0, out + err)
        self.assertEqual(out.strip(), "12 of 12 common trials equal (ignoring times)")

    def test_differing_outcome_field_is_reported_with_exit_one(self):
        a = self.records()
        b = json.loads(json.dumps(a))
        b[4].update(success=True, failure="none")  # flat seed 4: missed in A
        rc, out, _ = self.compare(a, b)
        self.assertEqual(rc, 1)
        lines = out.strip().splitlines()
        self.assertEqual(len(lines), 2, out)
        self.assertTrue(lines[0].startswith("classical/tape/flat/4/pinch differs: "), lines[0])
        self.assertIn('.failure: "missed" != "none"', lines[0])
        self.assertIn(".success: false != true", lines[0])
        self.assertEqual(lines[1], "11 of 12 common trials equal (ignoring times)")

    def test_nested_difference_is_reported_with_its_path(self):
        a = self.records()
        b = json.loads(json.dumps(a))
        b[7]["details"]["landed_on"] = "edge"
        b[7]["details"]["transitions"][0]["to"] = "close"
        rc, out, _ = self.compare(a, b)
        self.assertEqual(rc, 1)
        self.assertIn("classical/tape/crumpled/1/pinch differs: ", out)
        self.assertIn('.details.landed_on: "crease" != "edge"', out)
        self.assertIn(".details.transitions:", out)

    def test_wall_and_cpu_times_are_ignored(self):
        a = self.records()
        b = json.loads(json.dumps(a))
        for r in b:
            r["wall_time_s"] += 5.0
            d = r["details"]
            d["cpu_s"] *= 2
            d["execute_cpu_s"] += 1
            d["execute_wall_s"] += 1
            d["reachability"]["wall_s"] = 9.0
            d["model_cpu_s"] = 3.0  # a time only B has
        rc, out, err = self.compare(a, b)
        self.assertEqual(rc, 0, out + err)
        self.assertIn("12 of 12 common trials equal", out)

    def test_robot_time_is_not_ignored(self):
        a = self.records()
        b = json.loads(json.dumps(a))
        b[0]["decide_time_s"] += 0.5  # simulated time, not a measured one
        rc, out, _ = self.compare(a, b)
        self.assertEqual(rc, 1)
        self.assertIn(".decide_time_s:", out)

    def test_ignore_drops_key_at_any_depth(self):
        a = self.records()
        b = json.loads(json.dumps(a))
        for r in b:
            r["details"]["ball_between_pads"] = False  # only the newer records have it
            r["details"]["reachability"]["settled_from_cache"] = True
        rc, out, _ = self.compare(a, b)
        self.assertEqual(rc, 1)
        self.assertIn(".details.ball_between_pads (only in B)", out)
        self.assertIn("0 of 12 common trials equal", out)
        rc, out, _ = self.compare(a, b, "--ignore", "ball_between_pads")
        self.assertEqual(rc, 1)
        self.assertNotIn("ball_between_pads", out.splitlines()[0])
        self.assertIn(".details.reachability.settled_from_cache (only in B)", out)
        rc, out, err = self.compare(a, b, "--ignore", "ball_between_pads", "--ignore", "settled_from_cache")
        self.assertEqual(rc, 0, out + err)
        self.assertEqual(out.strip(),
                         "12 of 12 common trials equal (ignoring times, ball_between_pads, settled_from_cache)")

    def test_ignore_does_not_hide_other_differences(self):
        a = self.records()
        b = json.loads(json.dumps(a))
        b[2]["landed_on"] = "edge"
        b[2]["details"]["ball_between_pads"] = True
        rc, out, _ = self.compare(a, b, "--ignore", "ball_between_pads")
        self.assertEqual(rc, 1)
        self.assertIn('.landed_on: "crease" != "edge"', out)
        self.assertIn("11 of 12 common trials equal", out)

    def test_only_common_trials_are_compared(self):
        a = self.records()
        b = [r for r in a if r["bag"] == "flat"] + [record(99, True)]
        b += [dict(record(0, False), fidelity="full")]  # another fidelity: another trial
        rc, out, err = self.compare(a, b)
        self.assertEqual(rc, 0, out + err)
        self.assertEqual(out.strip(), "6 of 6 common trials equal (ignoring times)")

    def test_files_sharing_no_trial_are_an_error_not_equal(self):
        a = [record(s, True, bag="flat") for s in range(3)]
        b = [record(s, True, bag="crumpled") for s in range(3)]
        rc, out, err = self.compare(a, b)
        self.assertEqual(rc, 2, out + err)
        self.assertIn("share no trial", err)
        self.assertNotIn("equal", out)

    def test_bad_arguments_print_usage_and_exit_two(self):
        pa = write_jsonl(self.path("a.jsonl"), self.records())
        for args in ((), (pa,), (pa, pa, pa), (pa, pa, "--ignore")):
            rc, out, err = run_script("compare_records.py", *args)
            self.assertEqual(rc, 2, (args, out, err))
            self.assertNotIn("Traceback", err)


class LookSearch(unittest.TestCase):
    """scripts/look_search.py: the score it keeps a look by, on a synthetic realism report."""

    @staticmethod
    def report(hsv, stats):
        return {"hsv_bhattacharyya": hsv, "texture": {"64x36": {"stats": stats}}}

    def test_counts_statistics_within_and_charges_those_outside_by_their_range(self):
        m = load_script("look_search.py")
        stats = {
            "film.high_band_share": {"sim": 0.25, "real_min": 0.2, "real_max": 0.3},  # within
            "film.mean_abs_laplacian": {"sim": 50.0, "real_min": 60.0, "real_max": 70.0},  # 1 range below
            "zip.mean_abs_laplacian": {"sim": 200.0, "real_min": 40.0, "real_max": 60.0},  # capped at 3
            "planner.ball_radius_ref_px": {"sim": 99.0, "real_min": 35.0, "real_max": 41.0},  # not scored
            "all.high_band_share": {"sim": 0.1},  # no real range (256x144 style): not scored
        }
        total, within, hsv = m.score(self.report(0.24, stats))
        self.assertEqual(within, 1)
        self.assertAlmostEqual(total, 1 - 0.1 * (1.0 + 3.0))
        self.assertEqual(hsv, 0.24)

    def test_an_hsv_distance_over_the_target_outweighs_any_statistic(self):
        m = load_script("look_search.py")
        stats = {f"s{k}": {"sim": 1.0, "real_min": 0.0, "real_max": 2.0} for k in range(20)}
        over, within, _ = m.score(self.report(0.26, stats))
        self.assertEqual(within, 20)
        self.assertAlmostEqual(over, 20 - 100 * 0.01)
        # 0.02 over the target costs more than one statistic brought within the range.
        one_out = dict(stats, s0={"sim": 2.5, "real_min": 0.0, "real_max": 2.0})
        self.assertLess(m.score(self.report(0.27, stats))[0], m.score(self.report(0.25, one_out))[0])
        self.assertEqual(m.look_spec({"zip_haze": 0.5, "ball_taut_m": 0.01}),
                         "ball_taut_m=0.01,zip_haze=0.5")


class BallShading(unittest.TestCase):
    """scripts/ball_shading.py: how it reads the ball's shading and the shadow around it."""

    @staticmethod
    def frame(ball_top, ball_bottom, below=(90, 140, 60)):
        """64x36 BGR rows: the green mat, an orange disk of radius 4 at (32, 18) whose upper half is
        ball_top and lower half ball_bottom (BGR), and the mat below it (rows > 22) as `below`."""
        rows = []
        for y in range(36):
            row = []
            for x in range(64):
                if (x - 32) ** 2 + (y - 18) ** 2 <= 16:
                    row.append(ball_top if y < 18 else ball_bottom)
                else:
                    row.append(below if y > 22 else (90, 140, 60))
            rows.append(row)
        return rows

    def test_a_ball_lit_from_above_with_a_shadow_below_reads_positive_both_ways(self):
        m = load_script("ball_shading.py")
        self.assertTrue(m.is_ball(40, 90, 230))  # the orange ball
        self.assertFalse(m.is_ball(90, 140, 60))  # the mat
        lit = self.frame((60, 130, 250), (30, 60, 150), below=(40, 70, 30))
        pixels, sd, top_less_bottom, ring = m.ball_shading(lit)
        self.assertGreater(pixels, 40)
        self.assertGreater(sd, 10)
        self.assertGreater(top_less_bottom, 30)
        self.assertGreater(ring, 10)
        # Lit from below, no shadow: the signs turn.
        _, _, flipped, ring_flat = m.ball_shading(self.frame((30, 60, 150), (60, 130, 250)))
        self.assertLess(flipped, -30)
        self.assertAlmostEqual(ring_flat, 0.0)

    def test_a_frame_without_the_ball_is_skipped(self):
        m = load_script("ball_shading.py")
        mat = [[(90, 140, 60)] * 64 for _ in range(36)]
        self.assertIsNone(m.ball_shading(mat))
        n, means = m.summary([mat, self.frame((60, 130, 250), (30, 60, 150))])
        self.assertEqual(n, 1)
        self.assertEqual(len(means), 4)


class NpyFile(TempDirCase):
    """scripts/npy_file.py: the .npy reader every helper that reads the recordings uses."""

    @staticmethod
    def npy(version, header, data):
        """The bytes of an .npy file of format `version` with the header text and the data."""
        text = header.encode("latin1")
        size = struct.pack("<H", len(text)) if version == 1 else struct.pack("<I", len(text))
        return b"\x93NUMPY" + bytes([version, 0]) + size + text + data

    def test_header_and_data_of_format_versions_1_and_2(self):
        m = load_script("npy_file.py")
        data = struct.pack("<6d", *range(6))
        for version in (1, 2):
            path = self.path(f"v{version}.npy")
            with open(path, "wb") as f:
                f.write(self.npy(version, "{'descr': '<f8', 'fortran_order': False, "
                                          "'shape': (2, 3), }", data))
            header, raw = m.read(path)
            self.assertEqual(header["descr"], "<f8")
            self.assertEqual(header["shape"], (2, 3))
            self.assertEqual(raw, data)

    def test_a_file_that_is_not_a_c_order_npy_array_stops_naming_it(self):
        m = load_script("npy_file.py")
        cases = {"text.npy": b"not an array at all",
                 "fortran.npy": self.npy(1, "{'descr': '<f8', 'fortran_order': True, "
                                            "'shape': (1,), }", bytes(8)),
                 "header.npy": self.npy(1, "{'descr': '<f8'", b""),
                 "v9.npy": self.npy(1, "{}", b"").replace(b"NUMPY\x01", b"NUMPY\x09")}
        for name, content in cases.items():
            path = self.path(name)
            with open(path, "wb") as f:
                f.write(content)
            with self.assertRaises(SystemExit) as stop:
                m.read(path)
            self.assertIn(path, str(stop.exception))


class ClusterProjection(TempDirCase):
    """scripts/cluster_projection.py: throughput from records and the array job's makespan model."""

    def test_makespan_of_equal_trials_is_waves_of_start_up_plus_shard_time(self):
        m = load_script("cluster_projection.py")
        # 100 trials of 10 s, 10 tasks on 10 one-CPU slots: one wave of 5 s + 10 trials.
        self.assertAlmostEqual(m.makespan([10.0] * 100, 10, 10, 1, 5.0), 105.0)
        # 15 tasks on 10 slots: tasks 0-9 hold 7 trials (75 s), then tasks 10-14 hold 6 (65 s).
        self.assertAlmostEqual(m.makespan([10.0] * 100, 15, 10, 1, 5.0), 140.0)
        # Two workers per task share a shard's trials; 5 slots for 10 tasks make two waves.
        self.assertAlmostEqual(m.makespan([10.0] * 100, 10, 10, 2, 5.0), 55.0)
        self.assertAlmostEqual(m.makespan([10.0] * 100, 10, 5, 2, 5.0), 110.0)

    def test_one_long_trial_bounds_the_makespan_from_below(self):
        m = load_script("cluster_projection.py")
        times = [1.0] * 99 + [50.0]
        self.assertGreaterEqual(m.makespan(times, 100, 100, 1, 2.0), 52.0)
        self.assertAlmostEqual(m.task_duration([4.0, 3.0, 3.0, 2.0], 2, 0.0), 6.0)

    def test_prints_trials_per_cpu_hour_model_build_and_projection(self):
        d = os.path.join(self.tmp, "sweep")
        os.makedirs(d)
        recs = []
        for s in range(6):
            r = record(s, True)
            r["details"].update({"cpu_s": 18.0, "model_wall_s": 4.0 if s == 0 else 1.5,
                                 "prepare_wall_s": 0.0 if s % 2 else 3.0, "settled_from_cache": bool(s % 2)})
            recs.append(r)
        write_jsonl(os.path.join(d, "trials.jsonl"), recs)
        rc, out, err = run_script("cluster_projection.py", d, "--trials", "100", "--cores", "10",
                                  "--repeats", "3", "--startup-s", "5")
        self.assertEqual(rc, 0, err)
        self.assertIn("trials per CPU-hour: 200", out)
        self.assertIn("one-time model build per process: 2.50 s", out)
        self.assertIn("3.00 s settling, 0.00 s loading", out)
        # 10 tasks of 10 trials at 18 s on 10 cores: 5 + 180 s every draw (all trials equal).
        self.assertIn("10 cores,   10 tasks: median 0:03:05, 95th percentile 0:03:05 (ideal 0:03:00)", out)

    def test_reads_shards_not_the_merged_copy(self):
        d = os.path.join(self.tmp, "cluster")
        for i in range(2):
            os.makedirs(os.path.join(d, "shards", str(i)))
            write_jsonl(os.path.join(d, "shards", str(i), "trials.jsonl"),
                        [dict(record(2 * k + i, True), details={"cpu_s": 10.0, "model_wall_s": 1.0}) for k in range(2)])
        write_jsonl(os.path.join(d, "trials.jsonl"),
                    [dict(record(k, True), details={"cpu_s": 10.0}) for k in range(4)])
        rc, out, err = run_script("cluster_projection.py", d, "--trials", "10", "--cores", "2", "--repeats", "2")
        self.assertEqual(rc, 0, err)
        self.assertIn("fidelity pinch: 4 trials", out)

    def test_bad_arguments_exit_two_without_traceback(self):
        empty = os.path.join(self.tmp, "empty")
        os.makedirs(empty)
        for args in ((), (empty,), (os.path.join(self.tmp, "absent"),), (empty, "--cores"),
                     (empty, "--trials", "x"), (empty, "--bogus", "1")):
            rc, out, err = run_script("cluster_projection.py", *args)
            self.assertEqual(rc, 2, (args, out, err))
            self.assertNotIn("Traceback", err)


if __name__ == "__main__":
    unittest.main(verbosity=2)
