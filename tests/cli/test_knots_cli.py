"""Knots through the CLI (issue 19): `xylo knots` lists a pine preset's whorls and an oak's
scattered branches; the field's `knot` values say live, dead and clear where the list says; a bake
writes the `knot` grid; the reference sheet's script runs. Run with Debian's interpreter:
XYLO_BIN=build/tools/xylo /usr/bin/python3 -m unittest test_knots_cli"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

from cli_util import png_size, run_xylo, xylo_binary

ROOT = Path(__file__).resolve().parents[2]


def run(*args, check=True):
    return run_xylo(*args, timeout=600, check=check)


class Knots(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="xylo_knots_cli_")
        cls.dir = Path(cls.tmp.name)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def config(self, name, species, length_mm, seed=11):
        path = self.dir / f"{name}.toml"
        path.write_text(f'xylo = 1\nspecies = "{species}"\nseed = {seed}\n[log]\nlength_mm = {length_mm}\n'
                        f'[rings]\nyears = 40\n[bake]\nvoxel_mm = 1\n')
        return path

    def branches(self, cfg):
        return json.loads(run("knots", cfg, "--json").stdout)["branches"]

    def test_pine_grows_whorls_and_oak_scattered_branches(self):
        # Scots pine: 4 branches a whorl within ±15 mm (height_jitter_mm) of the whorl's height,
        # whorls 300 mm apart (the preset's whorl_spacing_mm).
        pine = self.branches(self.config("pine", "scots-pine", 2000))
        heights = sorted(b["y_mm"] for b in pine)
        whorls = []
        for y in heights:
            if whorls and y - whorls[-1][-1] < 100:
                whorls[-1].append(y)
            else:
                whorls.append([y])
        inner = whorls[1:-1]  # the end whorls may have branches beyond the log
        self.assertGreaterEqual(len(inner), 4)
        for w in inner:
            self.assertEqual(len(w), 4, w)
            self.assertLessEqual(max(w) - min(w), 30.0 + 1e-9, w)
        centres = [sum(w) / len(w) for w in inner]
        for a, b in zip(centres, centres[1:]):
            self.assertAlmostEqual(b - a, 300, delta=30)
        # White oak: scattered, about 3 a metre over 10 m (Poisson: 30 ± 4 σ = ±22), heights not in
        # whorls (few pairs closer than 100 mm).
        oak = self.branches(self.config("oak", "white-oak", 10000, seed=5))
        ys = sorted(b["y_mm"] for b in oak if 0 <= b["y_mm"] <= 10000)
        self.assertGreater(len(ys), 30 - 22)
        self.assertLess(len(ys), 30 + 22)
        close = sum(1 for a, b in zip(ys, ys[1:]) if b - a < 10)
        self.assertLess(close, len(ys) / 3)
        # A knot-free config has none to list.
        plain = self.dir / "plain.toml"
        plain.write_text("xylo = 1\n")
        p = run("knots", plain, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("knots: none", p.stderr)

    def test_the_field_is_live_then_dead_then_clear_along_a_branch(self):
        cfg = self.config("pine-axis", "scots-pine", 1400)
        listed = [b for b in self.branches(cfg) if 200 < b["y_mm"] < 1200 and isinstance(b["dead_to_mm"], float)]
        self.assertTrue(listed)
        b = listed[0]
        # Points on the axis (docs/knots.md: y(r) = y0 + D sqrt(r) + E r, θ(r) = θ0 + G ln(1 + r)):
        # live well inside live_to_mm, dead between it and dead_to_mm, clear beyond.
        def at(r):
            y = b["y_mm"] + b["rise"] * math.sqrt(r) + b["slope"] * r
            th = math.radians(b["azimuth_deg"]) + b["twist"] * math.log1p(r)
            return "%.4f,%.4f,%.4f" % (r * math.cos(th), y, r * math.sin(th))
        live, dead = b["live_to_mm"], b["dead_to_mm"]
        rs = [0.5 * live, 0.9 * live, live + 0.3 * (dead - live), live + 0.7 * (dead - live), dead + 5]
        args = []
        for r in rs:
            args += ["--at", at(r)]
        values = [p["knot"] for p in json.loads(run("sample", cfg, *args).stdout)]
        self.assertEqual(values, [1, 1, 2, 2, 0])

    def test_a_bake_writes_the_knot_grid(self):
        cfg = self.config("pine-bake", "scots-pine", 1400)
        b = [b for b in self.branches(cfg) if 200 < b["y_mm"] < 1200][0]
        x, y, z = b["death_point_mm"]
        out = self.dir / "knot.vdb"
        region = "%f,%f,%f,%f,%f,%f" % (x - 12, y - 12, z - 12, x + 12, y + 12, z + 12)
        run("bake", cfg, "--region", region, "-o", out)
        info = json.loads(run("info", out, "--json").stdout)
        grids = {g["name"]: g for g in info["grids"]}
        self.assertIn("knot", grids)
        self.assertGreater(grids["knot"]["active_voxels"], 100)

    def test_a_knot_grid_with_nothing_in_it_is_left_out_and_the_summary_says_why(self):
        # white-oak over the default 200 mm log: branches are placed, none reaches the log.
        out = self.dir / "oak.vdb"
        p = run("bake", "--species", "white-oak", "--voxel", "2", "-o", out)
        self.assertIn("left out the knot grid: no branch's knot comes into the log", p.stdout)
        self.assertIn("0 branches reach the log", run("knots", "--species", "white-oak").stdout)
        grids = {g["name"] for g in json.loads(run("info", out, "--json").stdout)["grids"]}
        self.assertNotIn("knot", grids)
        self.assertIn("vessel", grids)
        # Asked for by name it is written, empty, as asked.
        asked = self.dir / "asked.vdb"
        run("bake", "--species", "white-oak", "--voxel", "2", "--grids", "density,knot", "-o", asked)
        grids = {g["name"]: g for g in json.loads(run("info", asked, "--json").stdout)["grids"]}
        self.assertEqual(grids["knot"]["active_voxels"], 0)
        # A pine whose whorls reach the log keeps it.
        pine = self.dir / "pine.vdb"
        p = run("bake", self.config("pine-keeps", "scots-pine", 600), "--voxel", "3", "-o", pine)
        self.assertNotIn("left out", p.stdout)
        self.assertIn("knot", {g["name"] for g in json.loads(run("info", pine, "--json").stdout)["grids"]})

    def test_the_reference_sheet_script_runs(self):
        out = self.dir / "sheet.png"
        env = dict(os.environ)
        build = Path(xylo_binary()).parent.parent
        subprocess.run(["/usr/bin/python3", str(ROOT / "scripts" / "knot_sheet.py"), "--build", str(build), str(out)],
                       check=True, timeout=600, env=env, capture_output=True)
        w, h = png_size(out)
        self.assertGreater(w, 1000)
        self.assertGreater(h, 900)


if __name__ == "__main__":
    unittest.main()
