"""End-to-end tests of `xylo slice` through the built binary in $XYLO_BIN: outputs and bad input."""
# Run with Debian's interpreter (python3-numpy), e.g.
#   XYLO_BIN=build/tools/xylo /usr/bin/python3 -m unittest -v tests/cli/test_slice_cli.py

import os
import shutil
import subprocess
import tempfile
import unittest
from pathlib import Path
from cli_util import png_size, run_xylo, xylo_binary

XYLO = None

LOG = """\
xylo = 1
seed = 4
[log]
length_mm = 40
[rings]
years = 8
width_mm = 2.5
[grain.wavy]
amplitude = 0.15
wavelength_mm = 20
[vessels]
kind = "ring"
per_mm = 2
radius_mm = 0.1
band = 0.1
[bake]
voxel_mm = 0.5
"""


def setUpModule():
    global XYLO
    XYLO = xylo_binary()


class SliceCase(unittest.TestCase):
    def setUp(self):
        self.dir = Path(tempfile.mkdtemp(prefix="xylo-slice-"))
        self.addCleanup(shutil.rmtree, self.dir, ignore_errors=True)
        (self.dir / "log.toml").write_text(LOG)

    def run_xylo(self, *args):
        return run_xylo(*args, cwd=self.dir, timeout=120)

    def assertRejected(self, args, *fragments):
        r = self.run_xylo(*args)
        self.assertEqual(r.returncode, 2, f"{args}: expected exit 2, got {r.returncode}\n{r.stderr}")
        for f in fragments:
            self.assertIn(f, r.stderr, f"{args}: the message should contain {f!r}")
        self.assertNotIn("Traceback", r.stderr)
        self.assertLess(len(r.stderr), 2000, "a clear message, not a dump")
        leftovers = [p.name for p in self.dir.iterdir() if p.name not in ("log.toml", "log.vdb", "bad.vdb", "cut.vdb")]
        self.assertEqual(leftovers, [], "nothing written")
        return r


class Outputs(SliceCase):
    def test_config_face_to_exr_png_lic(self):
        """A tangential face of a config writes the EXR, the PNG preview and the LIC picture."""
        r = self.run_xylo("slice", "log.toml", "--preset", "tangential", "--distance", "10", "--size", "16,12",
                          "--px", "64", "-o", "face.exr", "--png", "face.png", "--lic", "flow.png")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("64 × 48 px", r.stdout)
        self.assertEqual((self.dir / "face.exr").read_bytes()[:4], b"\x76\x2f\x31\x01", "EXR magic number")
        self.assertEqual(png_size(self.dir / "face.png"), (64, 48))
        self.assertEqual(png_size(self.dir / "flow.png"), (64, 48))

    def test_sweep_writes_a_png_sequence_and_a_gif(self):
        """--sweep FROM,TO,STEPS writes STEPS numbered PNGs and an animated GIF."""
        r = self.run_xylo("slice", "log.toml", "--preset", "radial", "--size", "30,20", "--px", "40", "--grey",
                          "--png", "moku.png", "--sweep", "-10,10,5")
        self.assertEqual(r.returncode, 0, r.stderr)
        frames = sorted(p.name for p in self.dir.glob("moku-sweep-*.png"))
        self.assertEqual(frames, [f"moku-sweep-{i:03d}.png" for i in range(5)])
        gif = (self.dir / "moku-sweep.gif").read_bytes()
        self.assertEqual(gif[:6], b"GIF89a")
        self.assertIn(b"NETSCAPE2.0", gif, "loops")
        # The light moves, so the frames differ.
        self.assertNotEqual((self.dir / frames[0]).read_bytes(), (self.dir / frames[-1]).read_bytes())

    def test_a_bake_slices_too(self):
        """A baked .vdb slices like its config (same plane, same outputs)."""
        self.assertEqual(self.run_xylo("bake", "log.toml", "-o", "log.vdb", "-q").returncode, 0)
        r = self.run_xylo("slice", "log.vdb", "--preset", "end", "--height", "20", "--px", "50", "-o", "end.exr",
                          "--png", "end.png")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("vdb log.vdb", r.stdout)
        self.assertEqual(png_size(self.dir / "end.png"), (50, 50))


class BadInput(SliceCase):
    def test_zero_normal(self):
        """A zero --normal is refused, naming the option."""
        self.assertRejected(["slice", "log.toml", "--origin", "0,20,0", "--normal", "0,0,0", "-o", "x.exr"],
                            "--normal", "non-zero")

    def test_up_parallel_to_normal(self):
        """An --up parallel to the --normal is refused."""
        self.assertRejected(["slice", "log.toml", "--origin", "0,20,0", "--normal", "0,0,1", "--up", "0,0,-2",
                             "-o", "x.exr"], "--up", "parallel")

    def test_plane_that_misses_the_log(self):
        """A plane beside the log (or beyond its end) is refused before any work."""
        self.assertRejected(["slice", "log.toml", "--origin", "0,20,500", "--normal", "0,0,1", "--size", "10,10",
                             "-o", "x.exr"], "misses the log")
        self.assertRejected(["slice", "log.toml", "--preset", "end", "--height", "80", "-o", "x.exr"],
                            "misses the log")

    def test_corrupt_and_truncated_vdb(self):
        """A .vdb that is not one, or is cut short, is refused with a short message."""
        (self.dir / "bad.vdb").write_text("not a vdb\n")
        self.assertRejected(["slice", "bad.vdb", "--preset", "end", "-o", "x.exr"], "bad.vdb", "not a readable .vdb")
        self.assertEqual(self.run_xylo("bake", "log.toml", "-o", "log.vdb", "-q").returncode, 0)
        data = (self.dir / "log.vdb").read_bytes()
        (self.dir / "cut.vdb").write_bytes(data[: len(data) // 2])
        self.assertRejected(["slice", "cut.vdb", "--preset", "end", "-o", "x.exr"], "cut.vdb", "not a readable .vdb")

    def test_vdb_without_the_grids_asked_for(self):
        """Asking a bake for a channel whose grid it lacks is refused, naming both."""
        self.assertEqual(self.run_xylo("bake", "log.toml", "-o", "log.vdb", "-q", "--grids", "age,density").returncode, 0)
        self.assertRejected(["slice", "log.vdb", "--preset", "end", "--channels", "vessel", "-o", "x.exr"],
                            "vessel", "does not have")
        self.assertRejected(["slice", "log.vdb", "--preset", "end", "--png", "x.png"], "--png", "shaded")

    def test_bad_options(self):
        """Unknown presets and channels, a bad spp, no output at all."""
        self.assertRejected(["slice", "log.toml", "--preset", "diagonal", "-o", "x.exr"], "--preset")
        self.assertRejected(["slice", "log.toml", "--preset", "end", "--channels", "shine", "-o", "x.exr"],
                            "--channels", "shine")
        self.assertRejected(["slice", "log.toml", "--preset", "end", "--spp", "3", "-o", "x.exr"], "--spp")
        self.assertRejected(["slice", "log.toml", "--preset", "end"], "expected an output")
        self.assertRejected(["slice", "log.txt", "--preset", "end", "-o", "x.exr"], "expected a .toml config or")


if __name__ == "__main__":
    unittest.main()
