"""End-to-end tests of `xylo fit` through the built binary in $XYLO_BIN: profiles, face images
sliced by `xylo slice` (the round trip), the TOML fragment `xylo bake --patch` merges, plots,
and bad input."""
# Run with Debian's interpreter, e.g.
#   XYLO_BIN=build/tools/xylo /usr/bin/python3 -m unittest -v tests/cli/test_fit_cli.py

import json
import math
import os
import random
import subprocess
import tempfile
import tomllib
import unittest
from pathlib import Path
from cli_util import png_size, run_xylo, xylo_binary

XYLO = None

# A log of known wavy grain with texture to see it by: vessels and fibre cells.
WAVY = """\
xylo = 1
[log]
length_mm = 200
[rings]
years = 30
width_mm = 2.5
[grain.wavy]
amplitude = 0.15
wavelength_mm = 20
phase = 0.4
[vessels]
kind = "diffuse"
density_per_mm2 = 20
radius_mm = 0.05
[fiber]
shift = 0.3
cell_mm = 0.2
"""
A, L, PHASE = 0.15, 20.0, 0.4


def setUpModule():
    global XYLO
    XYLO = xylo_binary()


def wavy_profile(n, seed, noise=0.004, outliers=0.03, uneven=True):
    """(y_mm, angle_deg) rows of tan(angle) = A sin(2πy/L + phase) + N(0, noise), a fraction of
    them gross outliers (±0.1 to ±0.2 in slope), over 100 mm: 5 periods."""
    rng = random.Random(seed)
    rows = []
    for i in range(n):
        y = rng.uniform(0, 100) if uneven else 100 * i / (n - 1)
        g = A * math.sin(2 * math.pi * y / L + PHASE) + rng.gauss(0, noise)
        if rng.random() < outliers:
            g += rng.choice((-1, 1)) * rng.uniform(0.1, 0.2)
        rows.append((y, math.degrees(math.atan(g))))
    rows.sort()
    return rows


def write_csv(path, header, rows, comment=None):
    lines = ([f"# {comment}"] if comment else []) + [header]
    lines += [",".join(repr(v) if isinstance(v, float) else str(v) for v in row) for row in rows]
    Path(path).write_text("\n".join(lines) + "\n")


class FitCase(unittest.TestCase):
    def setUp(self):
        self.dir = Path(tempfile.mkdtemp(prefix="xylo-fit-"))
        (self.dir / "wavy.toml").write_text(WAVY)

    def tearDown(self):
        for p in sorted(self.dir.rglob("*"), reverse=True):
            p.unlink() if p.is_file() else p.rmdir()
        self.dir.rmdir()

    def run_xylo(self, *args, check=True):
        return run_xylo(*args, cwd=self.dir, check=check)

    def assert_input_error(self, args, *fragments):
        """Exit 2, one clear line on stderr naming every fragment, no output left behind."""
        r = self.run_xylo(*args, check=False)
        self.assertEqual(r.returncode, 2, f"{args}: {r.stderr}")
        for f in fragments:
            self.assertIn(f, r.stderr, f"{args}")
        self.assertNotIn("terminate", r.stderr)
        return r

    def fitted(self, path="fit.toml"):
        return tomllib.loads((self.dir / path).read_text())


class ProfileFits(FitCase):
    def test_wavy_profile_is_recovered_and_written_as_config(self):
        # 2,000 unevenly spaced points, slope noise 0.004, 3 % gross outliers: A and L within 2 %
        # (the library's tests show the reported errors are honest; at this noise they are ~0.1 %).
        write_csv(self.dir / "p.csv", "y_mm, angle_deg", wavy_profile(2000, 11), comment="scribe line, board 7")
        r = self.run_xylo("fit", "p.csv", "--model", "wavy", "-o", "fit.toml", "--plot", "fit.png")
        fit = self.fitted()["grain"]["wavy"]
        self.assertLess(abs(fit["amplitude"] - A) / A, 0.02)
        self.assertLess(abs(fit["wavelength_mm"] - L) / L, 0.02)
        self.assertLess(abs(math.remainder(fit["phase"] - PHASE, 2 * math.pi)), 0.05)
        self.assertIn("grain.wavy.amplitude = ", r.stdout)
        self.assertIn("±", r.stdout)
        self.assertIn("rejected", r.stdout)
        w, h = png_size(self.dir / "fit.png")
        self.assertGreaterEqual(w, 600)
        self.assertGreaterEqual(h, 400)
        # The fragment's comments say where it came from and what the numbers mean.
        text = (self.dir / "fit.toml").read_text()
        self.assertIn("p.csv", text)
        self.assertIn("standard error", text)

    def test_the_fragment_patches_a_bake(self):
        write_csv(self.dir / "p.csv", "y_mm,angle_deg", wavy_profile(600, 3, outliers=0))
        self.run_xylo("fit", "p.csv", "--model", "wavy", "-o", "fit.toml", "-q")
        fit = self.fitted()["grain"]["wavy"]
        self.run_xylo("bake", "wavy.toml", "--patch", "fit.toml", "--set", "log.length_mm=4", "--set",
                      "log.radius_mm=3", "--set", "bake.voxel_mm=0.5", "-o", "log.vdb", "-q")
        info = json.loads(self.run_xylo("info", "--json", "log.vdb").stdout)
        baked = tomllib.loads(info["metadata"]["xylo:config"])
        for key in ("amplitude", "wavelength_mm", "phase"):
            self.assertEqual(baked["grain"]["wavy"][key], fit[key], key)
        self.assertEqual(baked["vessels"]["density_per_mm2"], 20, "the rest of the config stands")

    def test_auto_says_what_it_chose_and_why(self):
        write_csv(self.dir / "p.csv", "y_mm,angle_deg", wavy_profile(800, 5))
        r = self.run_xylo("fit", "p.csv", "-o", "fit.toml")
        self.assertIn("auto chose wavy", r.stdout)
        self.assertIn("AICc", r.stdout)
        self.assertIn("wavy", self.fitted()["grain"])
        # A pure spiral trend (slope 0.05) with noise: spiral, whose fragment sets no wave.
        rng = random.Random(2)
        rows = [(y, math.degrees(math.atan(0.05 + rng.gauss(0, 0.01)))) for y in range(0, 300, 1)]
        write_csv(self.dir / "s.csv", "y_mm,angle_deg", rows)
        r = self.run_xylo("fit", "s.csv", "-o", "s.toml")
        self.assertIn("auto chose spiral", r.stdout)
        s = self.fitted("s.toml")["grain"]
        self.assertAlmostEqual(s["spiral"], 0.05, delta=0.003)  # σ/√300 = 6e-4: 5σ
        self.assertEqual(s["wavy"]["amplitude"], 0.0, "the spiral model holds the wave at zero")

    def test_offset_profile(self):
        # A scribe line's tangential offset: the integral of the slope, plus a constant.
        k = 2 * math.pi / L
        rng = random.Random(9)
        rows = [(y, 1.5 - A / k * math.cos(k * y + PHASE) + rng.gauss(0, 0.005)) for y in (i * 0.25 for i in range(400))]
        write_csv(self.dir / "o.csv", "y_mm,offset_mm", rows)
        self.run_xylo("fit", "o.csv", "--model", "wavy", "-o", "fit.toml", "--plot", "fit.svg")
        fit = self.fitted()["grain"]["wavy"]
        self.assertLess(abs(fit["amplitude"] - A) / A, 0.02)
        self.assertLess(abs(fit["wavelength_mm"] - L) / L, 0.02)
        svg = (self.dir / "fit.svg").read_text()
        self.assertTrue(svg.lstrip().startswith("<?xml") or svg.lstrip().startswith("<svg"))
        self.assertIn("</svg>", svg)

    def test_a_record_shorter_than_a_period_is_reported(self):
        rows = [r for r in wavy_profile(300, 4, outliers=0, uneven=False) if r[0] < 12]
        write_csv(self.dir / "p.csv", "y_mm,angle_deg", rows)
        self.assert_input_error(("fit", "p.csv", "--model", "wavy", "-o", "fit.toml"), "p.csv", "period")
        self.assertFalse((self.dir / "fit.toml").exists())


class RoundTrip(FitCase):
    """Slice a face of the known log, fit the image: A and L within 5 % (the issue's bound)."""

    def check_wavy(self, fit, what, tolerance=0.05):
        w = fit["grain"]["wavy"]
        self.assertLess(abs(w["amplitude"] - A) / A, tolerance, what)
        self.assertLess(abs(w["wavelength_mm"] - L) / L, tolerance, what)

    def test_tangential_face(self):
        # 20 × 80 mm at 0.05 mm, 30 mm from the pith: four periods of waves in the streaks.
        self.run_xylo("slice", "wavy.toml", "--preset", "tangential", "--distance", "30", "--size", "20,80",
                      "--px", "400", "-o", "face.exr", "--png", "face.png", "-q")
        r = self.run_xylo("fit", "--image", "face.exr", "-o", "fit.toml", "--plot", "fit.png")
        self.assertIn("tangential face, structure tensor", (self.dir / "fit.toml").read_text())
        self.assertIn("auto chose wavy", r.stdout)
        self.check_wavy(self.fitted(), "EXR")
        # The EXR's y is the log frame's, so the phase is the config's.
        self.assertLess(abs(math.remainder(self.fitted()["grain"]["wavy"]["phase"] - PHASE, 2 * math.pi)), 0.05)
        # Bands of 4 rows: a quarter of the points, the same grain.
        r4 = self.run_xylo("fit", "--image", "face.exr", "--model", "wavy", "--band-px", "4", "--smoothing-px", "2",
                           "-o", "band4.toml")
        self.assertIn("measured 398 bands", r4.stdout)
        self.check_wavy(self.fitted("band4.toml"), "4-row bands")
        self.assert_input_error(("fit", "--image", "face.exr", "--band-px", "0", "-o", "x.toml"), "row band")
        # The measured profile, saved, fits again to the same parameters (to float rounding).
        self.run_xylo("fit", "--image", "face.exr", "--model", "wavy", "--save-profile", "measured.csv",
                      "-o", "again.toml", "-q")
        self.assertIn("vessel.V", (self.dir / "measured.csv").read_text().splitlines()[0])
        self.run_xylo("fit", "measured.csv", "--model", "wavy", "-o", "csv.toml", "-q")
        for key in ("amplitude", "wavelength_mm", "phase"):
            self.assertAlmostEqual(self.fitted("csv.toml")["grain"]["wavy"][key],
                                   self.fitted("again.toml")["grain"]["wavy"][key], delta=1e-9)
        self.assert_input_error(("fit", "--image", "face.exr", "--channel", "bark.V", "-o", "x.toml"),
                                "face.exr", "--channel bark.V")
        # Its PNG preview (shaded colour, 8 bits) with the pixel size given.
        self.assert_input_error(("fit", "--image", "face.png", "-o", "png.toml"), "face.png", "--pixel-mm")
        self.run_xylo("fit", "--image", "face.png", "--pixel-mm", "0.05", "--model", "wavy", "-o", "png.toml", "-q")
        self.check_wavy(self.fitted("png.toml"), "PNG")
        # The tree axis given wrong (the streaks run up the image): said, not silently fitted.
        r = self.run_xylo("fit", "--image", "face.png", "--pixel-mm", "0.05", "--axis", "right", "--model", "spiral",
                          "-o", "wrong.toml", "-q", check=False)
        self.assertIn("is the tree axis (--axis) right?", r.stderr)

    def test_radial_face_from_dive_angle(self):
        self.run_xylo("slice", "wavy.toml", "--preset", "radial", "--size", "40,80", "--px", "200",
                      "-o", "face.exr", "-q")
        r = self.run_xylo("fit", "--image", "face.exr", "--model", "wavy", "-o", "fit.toml")
        self.assertIn("radial face, dive.V", (self.dir / "fit.toml").read_text())
        self.check_wavy(self.fitted(), "dive.V")
        # Without dive.V a radial face cannot be measured (its streaks do not show the slope).
        self.run_xylo("slice", "wavy.toml", "--preset", "radial", "--size", "40,80", "--px", "100",
                      "--channels", "reflectance", "-o", "plain.exr", "-q")
        self.assert_input_error(("fit", "--image", "plain.exr", "-o", "x.toml"), "plain.exr", "dive.V")


class BadInput(FitCase):
    def write(self, name, text):
        (self.dir / name).write_text(text)
        return name

    def test_columns(self):
        self.assert_input_error(("fit", self.write("a.csv", "angle_deg\n1\n2\n"), "-o", "f.toml"),
                                "a.csv:1", "missing column y_mm")
        self.assert_input_error(("fit", self.write("b.csv", "# note\ny_mm,angel_deg\n1,2\n"), "-o", "f.toml"),
                                "b.csv:2", "unknown column \"angel_deg\"", "did you mean angle_deg")
        self.assert_input_error(("fit", self.write("c.csv", "y_mm\n1\n2\n"), "-o", "f.toml"),
                                "c.csv:1", "angle_deg", "offset_mm")
        self.assert_input_error(("fit", self.write("d.csv", "y_mm,angle_deg,offset_mm\n1,2,3\n"), "-o", "f.toml"),
                                "d.csv:1", "exactly one")
        self.assert_input_error(("fit", self.write("e.csv", "y_mm,angle_deg,r_mm\n1,2,3\n"), "-o", "f.toml"),
                                "e.csv:1", "--ring-width")
        self.assertFalse((self.dir / "f.toml").exists())

    def test_values_with_their_line_numbers(self):
        rows = "".join(f"{y},{0.5 * y}\n" for y in range(10))
        self.assert_input_error(("fit", self.write("n.csv", "y_mm,angle_deg\n" + rows + "10,nan\n"), "-o", "f.toml"),
                                "n.csv:12", "angle_deg", "finite number")
        self.assert_input_error(("fit", self.write("x.csv", "y_mm,angle_deg\n1,2\n# c\n\n2,abc\n"), "-o", "f.toml"),
                                "x.csv:5", "expected a number", "abc")
        self.assert_input_error(("fit", self.write("s.csv", "y_mm,angle_deg\n1,2\n2\n"), "-o", "f.toml"),
                                "s.csv:3", "expected 2 values")
        self.assert_input_error(("fit", self.write("i.csv", "y_mm,angle_deg\n1,2\n2,inf\n"), "-o", "f.toml"),
                                "i.csv:3")
        self.assert_input_error(("fit", self.write("h.csv", "y_mm,angle_deg\n"), "-o", "f.toml"), "h.csv", "no data")
        self.assert_input_error(("fit", "no_such.csv", "-o", "f.toml"), "no_such.csv", "cannot read")
        rows = "".join(f"{y},{0.5 * y},{2 * y}\n" for y in range(10))
        self.write("r.csv", "y_mm,angle_deg,r_mm\n" + rows)
        for width in ("0", "-1", "nan"):
            self.assert_input_error(("fit", "r.csv", "--ring-width", width, "-o", "f.toml"), "--ring-width")
        self.assert_input_error(("fit", self.write("w.csv", "y_mm,angle_deg,weight\n1,2,1\n2,3,1e-300\n3,1,1\n"),
                                 "--model", "spiral", "-o", "f.toml"), "w.csv", "weights span")
        self.assert_input_error(("fit", self.write("steep.csv", "".join(["y_mm,angle_deg\n"] +
                                 [f"{y},{80 + 0.1 * (y % 3)}\n" for y in range(30)])), "--model", "spiral",
                                 "-o", "f.toml"), "steep.csv", "outside what a log config accepts")

    def test_a_byte_order_mark_and_crlf_are_fine(self):
        rows = "".join(f"{y},{math.degrees(math.atan(0.05))}\r\n" for y in range(40))
        (self.dir / "bom.csv").write_bytes(b"\xef\xbb\xbf" + ("y_mm, angle_deg\r\n" + rows).encode())
        self.run_xylo("fit", "bom.csv", "--model", "spiral", "-o", "f.toml", "-q")
        self.assertAlmostEqual(self.fitted("f.toml")["grain"]["spiral"], 0.05, delta=1e-9)

    def test_too_few_points_and_one_y(self):
        self.assert_input_error(("fit", self.write("few.csv", "y_mm,angle_deg\n1,2\n2,3\n3,1\n"), "--model", "wavy",
                                 "-o", "f.toml"), "few.csv", "3 points", "parameters")
        self.assert_input_error(("fit", self.write("one.csv", "y_mm,angle_deg\n" + "5,1\n" * 20), "-o", "f.toml"),
                                "one.csv", "one y")

    def test_options_and_nothing_lost(self):
        write_csv(self.dir / "p.csv", "y_mm,angle_deg", wavy_profile(300, 1))
        (self.dir / "keep.toml").write_text("# mine\n")
        self.assert_input_error(("fit", "p.csv", "--model", "sinus", "-o", "keep.toml"), "--model")
        self.assert_input_error(("fit", "p.csv", "--loss", "l3", "-o", "keep.toml"), "--loss")
        self.assert_input_error(("fit", "p.csv", "--plot", "fit.jpg", "-o", "keep.toml"), "fit.jpg", ".png or .svg")
        self.assert_input_error(("fit", "p.csv", "-o", "no/such/dir/f.toml"), "no/such/dir")
        self.assert_input_error(("fit", "p.csv", "--image", "face.exr", "-o", "keep.toml"), "not both")
        self.assert_input_error(("fit", "-o", "keep.toml"), "a profile CSV or --image")
        self.assert_input_error(("fit", "--image", "face.tif", "-o", "keep.toml"), "face.tif", ".png or .exr")
        self.assert_input_error(("fit", "p.csv", "--pixel-mm", "0.1", "-o", "keep.toml"), "--pixel-mm", "--image")
        self.assert_input_error(("fit", "p.csv", "--channel", "vessel.V", "-o", "keep.toml"), "--channel")
        self.assert_input_error(("fit", "p.csv", "--band-px", "4", "-o", "keep.toml"), "--band-px")
        self.assert_input_error(("fit", "p.csv", "--save-profile", "m.csv", "-o", "keep.toml"), "--save-profile")
        self.assertEqual((self.dir / "keep.toml").read_text(), "# mine\n", "a failed fit leaves the old file")
        self.assertEqual(sorted(p.name for p in self.dir.iterdir()), ["keep.toml", "p.csv", "wavy.toml"])


if __name__ == "__main__":
    unittest.main()


MOKUME = Path(__file__).resolve().parents[1] / "data" / "mokume"


class BlockFitCli(FitCase):
    """`xylo fit --block` on a real photographed cube (H11, three of its faces to keep it quick):
    the config it writes is complete and slices in the block's frame; the faces it did not use
    are scored as predictions; the report and picture are what they say."""

    def test_a_real_cube_fits_and_its_config_slices_in_the_block_frame(self):
        r = self.run_xylo("fit", "--block", MOKUME / "H11", "--size-mm", "50", "--faces", "BDE", "-o", "fit.toml",
                          "--report", "fit.json", "--plot", "fit.png", "--threads", "2")
        self.assertIn("face A (predicted)", r.stdout)
        report = json.loads((self.dir / "fit.json").read_text())
        self.assertEqual([f["face"] for f in report["faces"]], list("ABCDEF"))
        self.assertEqual([f["fitted"] for f in report["faces"]], [c in "BDE" for c in "ABCDEF"])
        for f in report["faces"]:
            self.assertTrue(math.isfinite(f["ring_rms_mm"]) and f["ring_rms_mm"] > 0, f)
            self.assertTrue(math.isfinite(f["color_delta_e"]), f)
        self.assertGreater(report["rings_seen"], 5)
        d = report["pith_direction"]
        self.assertAlmostEqual(d[0] ** 2 + d[1] ** 2 + d[2] ** 2, 1.0, places=9)
        # The picture: six columns of 256 px and three rows.
        w, h = png_size(self.dir / "fit.png")
        self.assertEqual((w, h), (6 * 256 + 5 * 4, 3 * 256 + 2 * 4))
        # The config is complete: it reads back and slices each face of the block.
        cfg = tomllib.loads((self.dir / "fit.toml").read_text())
        self.assertEqual(cfg["block"]["size_mm"], [50.0, 50.0, 50.0])
        self.assertEqual(len(cfg["block"]["placement"]), 16)
        self.assertEqual(len(cfg["rings"]["widths_mm"]), cfg["rings"]["years"])
        for face in "AB":
            self.run_xylo("slice", "fit.toml", "--frame", "block", "--preset", face, "--px", "64", "--png", f"{face}.png", "-q")
            self.assertEqual(png_size(self.dir / f"{face}.png"), (64, 64))
        # A plane through the block's inside, given in its frame.
        self.run_xylo("slice", "fit.toml", "--frame", "block", "--origin", "0,5,0", "--normal", "0.3,1,0", "--size", "40,40",
                      "--px", "32", "--png", "inside.png", "-q")
        # The block baked in its own frame: centred, its size, with the surface of its faces.
        self.run_xylo("bake", "fit.toml", "--frame", "block", "--voxel", "2", "-o", "block.vdb", "-q")
        info = self.run_xylo("info", "block.vdb").stdout
        self.assertIn("surface", info)
        self.assertIn("bbox mm [-24.000, -24.000, -24.000] .. [24.000, 24.000, 24.000]", info)  # voxel centres
        self.assertIn("xylo:frame = block", info)
        self.assertNotIn("xylo:sawing", info)
        # The null model fits too, and says so.
        n = self.run_xylo("fit", "--block", MOKUME / "H11", "--size-mm", "50", "--faces", "BDE", "--null",
                          "--report", "null.json", "-q")
        self.assertEqual(n.returncode, 0)
        null = json.loads((self.dir / "null.json").read_text())
        self.assertEqual(len(null["faces"]), 6)

    def test_rings_found_in_the_photos_without_maps(self):
        # H11's photos alone (no ring maps copied): the rings are found in them, the picture
        # draws what was found, the report scores the faces against those lines.
        photos = self.dir / "photos"
        photos.mkdir()
        for face in "BDE":
            (photos / f"{face}_col.png").write_bytes((MOKUME / "H11" / f"{face}_col.png").read_bytes())
        r = self.run_xylo("fit", "--block", photos, "--size-mm", "50", "--report", "found.json", "--plot", "found.png",
                          "-o", "found.toml")
        self.assertIn("rings found in the photos", r.stdout)
        report = json.loads((self.dir / "found.json").read_text())
        self.assertGreater(report["rings_seen"], 5)
        for f in report["faces"]:
            self.assertTrue(math.isfinite(f["ring_rms_mm"]), f)
        self.assertEqual(png_size(self.dir / "found.png"), (3 * 256 + 2 * 4, 3 * 256 + 2 * 4))


class FaceSurveyCli(FitCase):
    """`xylo fit --image` on the real faces of tests/data/mokume says what each shows, and is
    decisive only where the face shows fibre streaks (a ring figure, end grain or a knot's rings
    are lines a slope fit would take for grain)."""

    CASES = {
        ("CN03", "A"): "bands of rings", ("CN03", "F"): "bands of rings",   # ring figure
        ("H11", "A"): "bands of rings",
        ("CN03", "B"): "end grain", ("H11", "D"): "end grain",              # end faces
        ("H11", "C"): "a knot near",                                          # a knot's rings
        ("CN03", "C"): "fibre streaks", ("H11", "E"): "fibre streaks",      # long grain
    }

    def test_each_face_says_what_it_shows(self):
        for (cube, face), shows in self.CASES.items():
            with self.subTest(cube=cube, face=face):
                r = self.run_xylo("fit", "--image", MOKUME / cube / f"{face}_col.png", "--pixel-mm", "0.1953")
                line = next(l for l in r.stdout.splitlines() if l.startswith("the face shows"))
                self.assertIn(shows, line)
                chose = next(l for l in r.stdout.splitlines() if l.startswith("auto chose"))
                if shows == "fibre streaks":
                    self.assertIn("decisive;", chose)
                    self.assertNotIn("warning", r.stderr)
                else:
                    self.assertIn("not decisive: the face shows", chose)
                    self.assertNotIn("is decisive", chose)
                    self.assertIn("warning", r.stderr)
