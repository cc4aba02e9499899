"""End-to-end tests of the xylo command line (bake, info) through the built binary in $XYLO_BIN."""
# Run with Debian's interpreter, which sees python3-openvdb and python3-numpy:
#   XYLO_BIN=build/tools/xylo /usr/bin/python3 -m unittest -v tests/cli/test_cli.py
# Every test works in its own temporary folder with tiny configs; the whole suite takes about
# 15 s on 2 cores, 3 s of it in the two SIGINT tests.

import json
import math
import os
import re
import resource
import shutil
import signal
import subprocess
import tempfile
import threading
import time
import tomllib
import unittest
from dataclasses import dataclass
from pathlib import Path
from cli_util import SLOW, xylo_binary

try:
    import numpy as np
    import pyopenvdb as vdb
except ImportError as e:  # the pyenv python3 on PATH does not see Debian's packages
    raise ImportError(f"{e}: run this suite with /usr/bin/python3 (Debian's python3-openvdb and python3-numpy)")

XYLO = None  # the binary, set by setUpModule from $XYLO_BIN


def setUpModule():
    global XYLO
    XYLO = xylo_binary()


# ---------------------------------------------------------------------------------------
# Configs. All tiny: a 5-year log of 2 mm rings (radius 10 mm), 10 mm long, 1 mm voxels,
# about 3 k voxels (SLOW, in cli_util, takes a few seconds: for the SIGINT tests).

TINY = """\
xylo = 1
seed = 3

[log]
length_mm = 10

[rings]
years = 5
width_mm = 2

[bake]
voxel_mm = 1
"""

# TINY with grain, fluctuation, taper and a brightness shift, at 0.5 mm (~26 k voxels):
# fibre directions, ages and reflectances that are not trivially constant.
GRAIN = """\
xylo = 1
seed = 5

[log]
length_mm = 10

[rings]
years = 5
width_mm = 2
fluctuation = 0.1
fluctuation_years = 2
taper_mm_per_m = 5

[grain]
spiral = 0.05

[grain.wavy]
amplitude = 0.05
wavelength_mm = 7

[fiber]
shift = 0.2
cell_mm = 0.5

[bake]
voxel_mm = 0.5
"""

# Every effect on, including semi-ring vessels and rays, over a small region: exercises
# every companion key in the resolved config.
RICH = """\
xylo = 1
seed = 11

[log]
length_mm = 10
radius_mm = 9

[rings]
years = 5
width_mm = 2
width_jitter = 0.2
juvenile = 0.3
juvenile_years = 2
fluctuation = 0.1
fluctuation_years = 2
eccentricity = 0.05
eccentricity_azimuth_deg = 30
taper_mm_per_m = 5
sapwood_years = 2

[grain]
spiral = 0.03
spiral_per_year = 0.001

[grain.wavy]
amplitude = 0.05
wavelength_mm = 7
phase = 0.3

[grain.interlocked]
amplitude = 0.02
period_years = 3

[grain.noise]
max = 0.02
scale_mm = 5

[fiber]
shift = 0.1
cell_mm = 0.4
length_mm = 1.5

[vessels]
kind = "semi-ring"
radius_mm = 0.1
radius_sd_mm = 0.02
density_per_mm2 = 2
per_mm = 2
band = 0.2
jitter = 0.1
latewood_radius_mm = 0.05
latewood_density_per_mm2 = 1

[rays]
density_per_mm2 = 0.1
width_mm = 0.2
height_mm = 3
length_years = 2

[bake]
voxel_mm = 1
region_mm = [-5, 0, -5, 5, 10, 5]
"""

# ~19 M voxels: about 4 s on 2 cores here (3 s compute, 1 s write).

DEFAULT_GRIDS = {"density", "color", "reflectance", "fiber", "age"}
VESSELS_ON = ["--set", "vessels.kind=diffuse", "--set", "vessels.radius_mm=0.1", "--set", "vessels.density_per_mm2=2"]
RAYS_ON = ["--set", "rays.density_per_mm2=0.1", "--set", "rays.width_mm=0.2", "--set", "rays.height_mm=3",
           "--set", "rays.length_years=2"]

# Limits for `xylo info` on damaged files, so that a garbage length field cannot take the machine
# down: reading a good file of this suite needs well under 100 MB (about 40 MB resident).
INFO_MEMORY_LIMIT = 1 << 30
INFO_OUTPUT_LIMIT = 1 << 20


# ---------------------------------------------------------------------------------------
# Running the binary.

@dataclass
class Run:
    rc: int
    out: str
    err: str            # at most the first 64 kB of stderr
    err_bytes: int      # the full size of stderr
    seconds: float
    max_rss_mb: float   # the peak RSS of this one process (see idle_rss_mb)


def run_xylo(args, cwd, timeout=60, limit_resources=False):
    """Runs xylo with args in cwd, stdout and stderr to files; returns a Run.

    os.wait4 reaps the child so that its own peak RSS is known. limit_resources caps its
    address space and the size of any file it writes (stderr included) — not the address space of
    a sanitized xylo (XYLO_SANITIZED, set by CTest in a sanitizer build): ASan's shadow memory is
    terabytes of it, and ASan's own allocator checks each allocation."""
    def limits():
        if not os.environ.get("XYLO_SANITIZED"):
            resource.setrlimit(resource.RLIMIT_AS, (INFO_MEMORY_LIMIT, INFO_MEMORY_LIMIT))
        resource.setrlimit(resource.RLIMIT_FSIZE, (INFO_OUTPUT_LIMIT, INFO_OUTPUT_LIMIT))

    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        start = time.monotonic()
        proc = subprocess.Popen([XYLO, *map(str, args)], cwd=cwd, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
                                preexec_fn=limits if limit_resources else None)
        timer = threading.Timer(timeout, proc.kill)
        timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        finally:
            timer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)  # already reaped: tell Popen
        seconds = time.monotonic() - start
        if seconds >= timeout:
            raise AssertionError(f"xylo {' '.join(map(str, args))} did not finish within {timeout} s")
        err_bytes = os.fstat(err.fileno()).st_size
        out.seek(0)
        err.seek(0)
        return Run(proc.returncode, out.read().decode(errors="replace"), err.read(65536).decode(errors="replace"),
                   err_bytes, seconds, usage.ru_maxrss / 1024.0)


def idle_rss_mb():
    """The peak RSS run_xylo reports now for `xylo --version`: the baseline for "nothing allocated".

    It includes this Python process's own RSS, which Linux carries across fork and exec."""
    return run_xylo(["--version"], cwd=tempfile.gettempdir()).max_rss_mb


def xylo_cmd(args):
    return "xylo " + " ".join(map(str, args))


def dry_run_parts(stdout):
    """Splits `bake --dry-run` output into (resolved config text, voxel line, memory line)."""
    lines = stdout.splitlines()
    voxels = [line for line in lines if line.startswith("# voxels:")]
    memory = [line for line in lines if line.startswith("# memory:")]
    config = "\n".join(line for line in lines if not line.startswith("#")).strip() + "\n"
    return config, voxels, memory


class XyloTestCase(unittest.TestCase):
    """A temporary folder per test (self.dir) with an empty output folder (self.out) in it."""

    def setUp(self):
        tmp = tempfile.TemporaryDirectory(prefix="xylo-cli-")
        self.addCleanup(tmp.cleanup)
        self.dir = Path(tmp.name)
        self.out = self.dir / "out"
        self.out.mkdir()

    def write(self, name, text):
        path = self.dir / name
        path.write_text(text)
        return path

    def xylo(self, *args, **kwargs):
        return run_xylo(args, cwd=self.dir, **kwargs)

    def assertExit(self, run, code, args=()):
        why = " (SIGXFSZ: it wrote more than the 1 MB allowed)" if run.rc == -signal.SIGXFSZ else ""
        self.assertEqual(run.rc, code, f"{xylo_cmd(args)}: exit {run.rc}{why}, expected {code}\n"
                                       f"stdout: {run.out[:2000]}\nstderr: {run.err[:2000]}")

    def assertCleanError(self, run, args, fragments):
        """Exit 2 with one short `xylo: error:` message containing every fragment."""
        self.assertExit(run, 2, args)
        self.assertLess(run.err_bytes, 4000, f"{xylo_cmd(args)}: a {run.err_bytes}-byte message: {run.err[:300]!r}")
        self.assertTrue(run.err.startswith("xylo: error: "), f"{xylo_cmd(args)}: stderr {run.err!r}")
        for bad in ("Traceback", "terminate called", "Aborted", "what():"):
            self.assertNotIn(bad, run.err)
        for fragment in fragments:
            self.assertIn(fragment, run.err, f"{xylo_cmd(args)}: the message should contain {fragment!r}")

    def assertFolderHolds(self, folder, names=()):
        """The folder holds exactly these files: no output, no stray temporary file."""
        self.assertEqual(sorted(os.listdir(folder)), sorted(names), f"contents of {folder}")

    def assertRejected(self, args, *fragments):
        """`xylo bake ... -o out/out.vdb` exits 2 with those fragments and writes nothing."""
        args = ["bake", *args, "-o", "out/out.vdb"]
        run = self.xylo(*args)
        self.assertCleanError(run, args, fragments)
        self.assertEqual(run.out, "", "nothing on stdout after an error")
        self.assertFolderHolds(self.out)
        return run

    def bake(self, config_text, *args, name="out.vdb"):
        """Bakes config_text (written as log.toml) to out/name; asserts success; returns (path, Run)."""
        self.write("log.toml", config_text)
        args = ["bake", "log.toml", "-o", f"out/{name}", *args]
        run = self.xylo(*args)
        self.assertExit(run, 0, args)
        return self.out / name, run

    def dry_run(self, config_path, *args):
        args = ["bake", config_path, "--dry-run", *args]
        run = self.xylo(*args)
        self.assertExit(run, 0, args)
        return run

    def info_json(self, path):
        run = self.xylo("info", path, "--json")
        self.assertExit(run, 0, ["info", path, "--json"])
        return json.loads(run.out)


def grid_names(path):
    return {g.name for g in vdb.readAll(str(path))[0]}


def active_values(grid):
    """Every active value of a pyopenvdb grid as a numpy array (tiles once each)."""
    return np.array([item["value"] for item in grid.citerOnValues()], dtype=np.float64)


# ---------------------------------------------------------------------------------------

class ConfigFileErrors(XyloTestCase):
    """Bad config files: exit 2, a message naming file, key and expectation, nothing written."""

    def reject_config(self, text, *fragments, name="log.toml"):
        self.write(name, text)
        return self.assertRejected([name], *fragments)

    def test_unknown_key_suggests_nearest(self):
        """A misspelt key in [rings] is reported with its line and the nearest known key."""
        self.reject_config(TINY.replace("width_mm = 2", "widht_mm = 2"),
                           "log.toml:9", "rings.widht_mm", "unknown key", "did you mean rings.width_mm")

    def test_unknown_section_suggests_nearest(self):
        """A misspelt section is reported with its line and the nearest known section (or a key in it)."""
        cases = [("[rings]", "[rigns]", "rigns", "did you mean rings"),
                 ("[log]", "[lgo]", "lgo", "did you mean log"),
                 ("[bake]", "[bkae]", "bkae", "did you mean bake")]
        for section, typo, key, suggestion in cases:
            with self.subTest(section=typo):
                self.reject_config(TINY.replace(section, typo), "log.toml:", key, "unknown key", suggestion)

    def test_value_where_a_section_is_expected(self):
        """`rings = 5` names rings as needing a table, instead of calling a known section unknown."""
        text = TINY.replace("[rings]\nyears = 5\nwidth_mm = 2\n", "").replace("seed = 3\n", "seed = 3\nrings = 5\n")
        run = self.reject_config(text, "log.toml:3", "rings", "table")
        self.assertNotIn("unknown key", run.err, "rings is a known section, given a number instead of a table")

    def test_wrong_type_string_for_number(self):
        """A string where a number is expected: key, "finite number" and the string given."""
        self.reject_config(TINY.replace("width_mm = 2", 'width_mm = "2"'),
                           "log.toml:9", "rings.width_mm", "expected a finite number", '"2"')

    def test_out_of_range_negative_width(self):
        """A negative ring width is out of range: key, the range and the value given."""
        self.reject_config(TINY.replace("width_mm = 2", "width_mm = -2"),
                           "log.toml:9", "rings.width_mm", "(0, 1000]", "got -2")

    def test_nan_value(self):
        """`nan` is valid TOML but not a valid width."""
        self.reject_config(TINY.replace("width_mm = 2", "width_mm = nan"),
                           "log.toml:9", "rings.width_mm", "finite number", "got nan")

    def test_missing_companion_key(self):
        """A wavy amplitude without its wavelength names the missing key and why it is needed."""
        self.reject_config(TINY + "\n[grain.wavy]\namplitude = 0.1\n",
                           "log.toml", "grain.wavy.wavelength_mm", "required", "grain.wavy.amplitude")

    def test_fluctuation_plus_eccentricity_at_least_one(self):
        """fluctuation + eccentricity = 1 is refused, naming both keys and their values."""
        text = TINY.replace("width_mm = 2", "width_mm = 2\nfluctuation = 0.6\nfluctuation_years = 3\n"
                                            "eccentricity = 0.4")
        self.reject_config(text, "log.toml:12", "rings.fluctuation + rings.eccentricity < 1", "0.6 + 0.4")

    def test_missing_schema_version(self):
        """A config without `xylo = 1` is refused, saying what to add."""
        self.reject_config(TINY.replace("xylo = 1\n", ""), "log.toml", "xylo", "missing", "xylo = 1")

    def test_wrong_schema_version(self):
        """`xylo = 2` is refused, naming the expected schema version."""
        self.reject_config(TINY.replace("xylo = 1", "xylo = 2"), "log.toml:1", "xylo", "schema version 1", "got 2")

    def test_toml_syntax_error_has_line_and_column(self):
        """A TOML syntax error gives file:line:col."""
        run = self.reject_config(TINY.replace("years = 5", "years = = 5"), "TOML syntax error")
        self.assertRegex(run.err, r"log\.toml:8:\d+: ")

    def test_missing_config_file(self):
        """A config path that does not exist is named as such."""
        self.assertRejected(["no-such.toml"], "no-such.toml", "no such file")


class SetOptionErrors(XyloTestCase):
    """The same errors arriving through --set: the message names the --set option."""

    def setUp(self):
        super().setUp()
        self.write("log.toml", TINY)

    def reject_set(self, *settings_and_fragments):
        *settings, fragments = settings_and_fragments
        args = ["log.toml"]
        for s in settings:
            args += ["--set", s]
        return self.assertRejected(args, *fragments)

    def test_unknown_key(self):
        """--set rings.widht_mm=2 suggests rings.width_mm."""
        self.reject_set("rings.widht_mm=2", ["--set rings.widht_mm=2", "unknown key", "did you mean rings.width_mm"])

    def test_wrong_type(self):
        """A quoted string for a number."""
        self.reject_set('rings.width_mm="abc"', ['--set rings.width_mm="abc"', "rings.width_mm", "finite number"])

    def test_out_of_range(self):
        """A negative width."""
        self.reject_set("rings.width_mm=-1", ["--set rings.width_mm=-1", "rings.width_mm", "(0, 1000]", "got -1"])

    def test_nan(self):
        """nan through --set."""
        self.reject_set("rings.width_mm=nan", ["--set rings.width_mm=nan", "rings.width_mm", "got nan"])

    def test_missing_companion_key(self):
        """--set grain.wavy.amplitude=0.1 without a wavelength names that --set option."""
        self.reject_set("grain.wavy.amplitude=0.1",
                        ["--set grain.wavy.amplitude=0.1", "grain.wavy.wavelength_mm", "required"])

    def test_fluctuation_plus_eccentricity(self):
        """The sum rule, broken by the last --set."""
        self.reject_set("rings.fluctuation=0.5", "rings.fluctuation_years=2", "rings.eccentricity=0.5",
                        ["--set rings.eccentricity=0.5", "rings.fluctuation + rings.eccentricity < 1"])

    def test_wrong_schema_version(self):
        """--set xylo=2."""
        self.reject_set("xylo=2", ["--set xylo=2", "schema version 1"])

    def test_unparseable_value(self):
        """A value that is neither TOML nor a bare word."""
        self.reject_set("rings.width_mm=[1,", ["--set rings.width_mm=[1,", "expected a TOML value"])

    def test_no_equals_sign(self):
        """--set without key=value."""
        self.reject_set("rings.width_mm", ["--set rings.width_mm", "expected key=value"])


class PatchErrors(XyloTestCase):
    """The same errors arriving through --patch FILE: the message names the patch file and line."""

    def setUp(self):
        super().setUp()
        self.write("log.toml", TINY)

    def reject_patch(self, text, *fragments):
        self.write("patch.toml", "# a patch\n" + text)
        return self.assertRejected(["log.toml", "--patch", "patch.toml"], *fragments)

    def test_unknown_key(self):
        """A misspelt key in a patch: its line and the nearest key."""
        self.reject_patch("[rings]\nwidht_mm = 2\n", "patch.toml:3", "rings.widht_mm", "did you mean rings.width_mm")

    def test_wrong_type(self):
        """A string for a number in a patch."""
        self.reject_patch('[rings]\nwidth_mm = "x"\n', "patch.toml:3", "rings.width_mm", "finite number", '"x"')

    def test_out_of_range(self):
        """A negative width in a patch."""
        self.reject_patch("[rings]\nwidth_mm = -3\n", "patch.toml:3", "rings.width_mm", "got -3")

    def test_nan(self):
        """nan in a patch."""
        self.reject_patch("[rings]\nwidth_mm = nan\n", "patch.toml:3", "rings.width_mm", "got nan")

    def test_missing_companion_key(self):
        """A patch turning wavy grain on without a wavelength names the patch and the amplitude's line."""
        self.reject_patch("[grain.wavy]\namplitude = 0.1\n", "patch.toml:3", "grain.wavy.wavelength_mm", "required")

    def test_fluctuation_plus_eccentricity(self):
        """The sum rule broken in a patch."""
        self.reject_patch("[rings]\nfluctuation = 0.7\nfluctuation_years = 2\neccentricity = 0.3\n",
                          "patch.toml:5", "rings.fluctuation + rings.eccentricity < 1")

    def test_wrong_schema_version(self):
        """A patch cannot change the schema version."""
        self.reject_patch("xylo = 2\n", "patch.toml:2", "xylo", "schema")

    def test_syntax_error(self):
        """A TOML syntax error in a patch gives patch:line:col."""
        run = self.reject_patch("[rings\nyears = 5\n", "TOML syntax error")
        self.assertRegex(run.err, r"patch\.toml:2:\d+: ")

    def test_missing_patch_file(self):
        """A patch that does not exist."""
        self.assertRejected(["log.toml", "--patch", "nope.toml"], "nope.toml", "no such file")


class CommandLineValueErrors(XyloTestCase):
    """Bad option values, unrepresentable voxels, the memory refusal and a missing output folder."""

    def setUp(self):
        super().setUp()
        self.write("log.toml", TINY)

    def test_region_with_five_numbers(self):
        """--region needs six numbers."""
        self.assertRejected(["log.toml", "--region", "1,2,3,4,5"], "--region", "x0,y0,z0,x1,y1,z1", "1,2,3,4,5")

    def test_unknown_grid_name(self):
        """--grids with an unknown name lists the known ones."""
        self.assertRejected(["log.toml", "--grids", "density,wood"], "--grids density,wood", 'unknown grid "wood"',
                            "density, color, reflectance")

    def test_unknown_units(self):
        """--units accepts m or mm only."""
        self.assertRejected(["log.toml", "--units", "km"], "--units", "m or mm", "km")

    def test_negative_voxel(self):
        """--voxel must be > 0."""
        self.assertRejected(["log.toml", "--voxel", "-1"], "--voxel", "> 0", "-1")

    def test_vessel_grid_without_vessels(self):
        """--grids vessel when vessels are off says why."""
        self.assertRejected(["log.toml", "--grids", "vessel"], "--grids vessel", '"vessel"', "vessels.kind")

    def test_voxel_too_small_for_metres(self):
        """A 10 µm voxel cannot be represented in metres: exit 2 pointing to --units mm; in mm it bakes."""
        self.assertRejected(["log.toml", "--voxel", "0.01"], "voxel", "--units mm")
        region = ["--region", "0,0,0,0.5,0.5,0.5"]  # 51³ voxels
        path, run = self.bake(TINY, "--voxel", "0.01", "--units", "mm", *region)
        self.assertTrue(path.is_file())
        self.assertIn("132651 voxels", run.out)
        self.assertFolderHolds(self.out, ["out.vdb"])

    def test_memory_refusal(self):
        """A bake far beyond the machine's memory is refused at once with the estimate and how to shrink it."""
        args = ["log.toml", "--set", "rings.years=500", "--set", "log.length_mm=10000", "--voxel", "0.05",
                "--units", "mm"]
        run = self.assertRejected(args, "bake needs about", "available", "shrink", "--voxel", "--region", "--grids")
        self.assertRegex(run.err, r"about [\d.]+ [kMGT]?B")
        self.assertLess(run.seconds, 10, "the refusal must come from the estimate, before any work")
        self.assertLess(run.max_rss_mb, idle_rss_mb() + 100, "nothing may be allocated before refusing")

    def test_output_folder_missing(self):
        """-o into a folder that does not exist fails with exit 2 before any work (a 4 s bake, refused at once)."""
        self.write("slow.toml", SLOW)
        args = ["bake", "slow.toml", "-o", "missing/out.vdb"]
        run = self.xylo(*args)
        self.assertCleanError(run, args, ["missing/out.vdb", "folder", "does not exist"])
        self.assertEqual(run.out, "")
        self.assertLess(run.max_rss_mb, idle_rss_mb() + 100, "the bake's grids (~600 MB) must not be allocated")
        self.assertFalse((self.dir / "missing").exists())


class DryRun(XyloTestCase):
    """--dry-run: the resolved config as TOML, the voxel count and memory; nothing written."""

    def test_prints_resolved_config_and_writes_nothing(self):
        """Exit 0, parseable TOML with every default filled in, voxel count and memory lines, no file."""
        self.write("log.toml", TINY)
        run = self.dry_run("log.toml", "-o", "out/out.vdb")
        self.assertFolderHolds(self.out)
        config = tomllib.loads(run.out)  # the comment lines are TOML comments
        self.assertEqual(config["xylo"], 1)
        self.assertEqual(config["seed"], 3)
        self.assertEqual(config["rings"]["years"], 5)
        self.assertEqual(config["rings"]["width_mm"], 2)
        self.assertEqual(config["log"]["length_mm"], 10)
        self.assertEqual(config["bake"]["voxel_mm"], 1)
        for structural in ("latewood_fraction", "earlywood_reflectance", "latewood_reflectance", "sapwood_years"):
            self.assertIn(structural, config["rings"])
        self.assertEqual(set(config["bake"]["grids"]), DEFAULT_GRIDS)
        self.assertEqual(config["vessels"]["kind"], "none")
        _, voxels, memory = dry_run_parts(run.out)
        self.assertEqual(len(voxels), 1, run.out)
        self.assertEqual(len(memory), 1, run.out)
        count = re.match(r"# voxels: (about )?(\d+) active", voxels[0])
        self.assertIsNotNone(count, voxels[0])
        self.assertGreater(int(count.group(2)), 0)
        self.assertRegex(memory[0], r"# memory: about [\d.]+ [kMGT]?B")
        if not count.group(1):  # an exact count must be what the bake makes
            self.bake(TINY, "-q")
            self.assertEqual(self.info_json(self.out / "out.vdb")["grids"][0]["active_voxels"], int(count.group(2)))

    def test_round_trip(self):
        """The resolved config, fed back in as a config, resolves to the same config and estimate."""
        self.write("log.toml", RICH)
        first = self.dry_run("log.toml")
        self.write("resolved.toml", first.out)
        second = self.dry_run("resolved.toml")
        self.assertEqual(tomllib.loads(first.out), tomllib.loads(second.out))
        config1, voxels1, memory1 = dry_run_parts(first.out)
        config2, voxels2, memory2 = dry_run_parts(second.out)
        self.assertEqual(config1, config2, "the resolved text itself")
        self.assertEqual(voxels1, voxels2)
        strip_available = lambda lines: [line.split("; available")[0] for line in lines]  # free memory varies
        self.assertEqual(strip_available(memory1), strip_available(memory2))


class BakedFile(XyloTestCase):
    """One small bake (GRAIN) read back by xylo info, vdb_print and pyopenvdb."""

    @classmethod
    def setUpClass(cls):
        tmp = tempfile.TemporaryDirectory(prefix="xylo-cli-baked-")
        cls.addClassCleanup(tmp.cleanup)
        cls.folder = Path(tmp.name)
        (cls.folder / "log.toml").write_text(GRAIN)
        cls.args = ["bake", "log.toml", "-o", "wood.vdb"]
        cls.baked = run_xylo(cls.args, cwd=cls.folder)
        cls.path = cls.folder / "wood.vdb"
        cls.config = tomllib.loads(GRAIN)

    def setUp(self):
        super().setUp()
        self.assertExit(self.baked, 0, self.args)

    def test_summary_line(self):
        """Exit 0, one summary line on stdout (voxels, grids, bytes, seconds), nothing on stderr, no temp file."""
        lines = self.baked.out.splitlines()
        self.assertEqual(len(lines), 1, self.baked.out)
        m = re.match(r"wrote wood\.vdb: (\d+) voxels, (\d+) grids \(([a-z,]+)\), [\d.]+ [kMG]?B, [\d.]+ s", lines[0])
        self.assertIsNotNone(m, lines[0])
        self.assertGreater(int(m.group(1)), 0)
        self.assertEqual(int(m.group(2)), 5)
        self.assertEqual(set(m.group(3).split(",")), DEFAULT_GRIDS)
        self.assertEqual(self.baked.err, "", "no progress output when stderr is not a terminal")
        self.assertFolderHolds(self.folder, ["log.toml", "wood.vdb"])

    def test_info_text(self):
        """`xylo info` lists each grid with its type, active voxels, bbox in mm and the metadata."""
        run = run_xylo(["info", self.path], cwd=self.folder)
        self.assertExit(run, 0, ["info", self.path])
        types = {"density": "float", "color": "vec3s", "reflectance": "float", "fiber": "vec3s", "age": "float"}
        for name, kind in types.items():
            self.assertRegex(run.out, rf"(?m)^\s+{name}\s+{kind}\b")
        counts = [int(c) for c in re.findall(r"active voxels (\d+)", run.out)]
        self.assertEqual(len(counts), 5, run.out)
        self.assertTrue(all(c > 0 for c in counts), counts)
        self.assertEqual(len(re.findall(r"bbox mm \[", run.out)), 5)
        for key in ("xylo:version", "xylo:schema", "xylo:seed", "xylo:units", "xylo:config"):
            self.assertIn(key, run.out)
        self.assertRegex(run.out, r"xylo:seed = 5\b")
        self.assertRegex(run.out, r"xylo:units = m\b")

    def test_info_json(self):
        """`xylo info --json`: names, types, classes, counts > 0, bbox in mm inside the log, metadata."""
        info = self.info_json(self.path)
        grids = {g["name"]: g for g in info["grids"]}
        self.assertEqual(set(grids), DEFAULT_GRIDS)
        for name, kind in {"density": "float", "color": "vec3s", "reflectance": "float", "fiber": "vec3s",
                           "age": "float"}.items():
            self.assertEqual(grids[name]["type"], kind, name)
        self.assertEqual(grids["density"]["class"], "fog volume")
        self.assertEqual(grids["fiber"]["vector_type"], "contravariant relative")
        self.assertEqual(grids["color"]["vector_type"], "invariant")
        radius = 5 * 2 * 1.1  # years × width × (1 + fluctuation)
        for name, g in grids.items():
            self.assertGreater(g["active_voxels"], 0, name)
            self.assertAlmostEqual(g["voxel_mm"], 0.5, places=9)
            x0, y0, z0, x1, y1, z1 = g["bbox_mm"]
            for v in (x0, z0, x1, z1):
                self.assertLessEqual(abs(v), radius + 1e-6, f"{name} bbox {g['bbox_mm']}")
            self.assertGreaterEqual(y0, -1e-9)
            self.assertLessEqual(y1, 10 + 1e-9)
            self.assertGreater(x1 - x0, 10, f"{name} bbox {g['bbox_mm']} should span the log (mm, not m)")
        meta = info["metadata"]
        self.assertTrue(meta["xylo:version"])
        self.assertEqual(str(meta["xylo:schema"]), "1")
        self.assertEqual(str(meta["xylo:seed"]), "5")
        self.assertEqual(meta["xylo:units"], "m")
        self.assertEqual(info["units"], "m")
        self.assertEqual(tomllib.loads(meta["xylo:config"])["grain"]["spiral"], 0.05)

    def test_vdb_print_reads_it(self):
        """Debian's vdb_print reads the file and lists every grid."""
        vdb_print = shutil.which("vdb_print") or "/usr/bin/vdb_print"
        if not os.path.exists(vdb_print):
            self.fail("vdb_print not found: install Debian's libopenvdb-tools")
        run = subprocess.run([vdb_print, str(self.path)], capture_output=True, text=True, timeout=60)
        self.assertEqual(run.returncode, 0, run.stderr)
        listed = {line.split()[0] for line in run.stdout.splitlines() if line.strip()}
        self.assertEqual(listed, DEFAULT_GRIDS, run.stdout)

    def test_pyopenvdb_reads_every_grid(self):
        """pyopenvdb: names, value types, grid classes, unit fibres, age >= 0, reflectance in [0, 1]."""
        grids, _ = vdb.readAll(str(self.path))
        grids = {g.name: g for g in grids}
        self.assertEqual(set(grids), DEFAULT_GRIDS)
        for name, kind in {"density": "float", "color": "vec3s", "reflectance": "float", "fiber": "vec3s",
                           "age": "float"}.items():
            self.assertEqual(grids[name].valueTypeName, kind, name)
        self.assertEqual(grids["density"].gridClass, vdb.GridClass.FOG_VOLUME)
        self.assertEqual(grids["fiber"].vectorType, "contravariant relative")
        values = {name: active_values(g) for name, g in grids.items()}
        for name, v in values.items():
            self.assertGreater(len(v), 0, name)
            self.assertTrue(np.isfinite(v).all(), f"{name} holds NaN or inf")
        lengths = np.linalg.norm(values["fiber"], axis=1)
        self.assertLess(np.abs(lengths - 1).max(), 1e-5, "fibre vectors must have unit length")
        self.assertGreater(values["fiber"][:, 1].min(), 0, "fibres point up the tree (+y)")
        self.assertGreaterEqual(values["age"].min(), 0)
        self.assertLessEqual(values["age"].max(), 5 + 1e-4, "age is at most the years")
        self.assertGreaterEqual(values["reflectance"].min(), 0)
        self.assertLessEqual(values["reflectance"].max(), 1)
        self.assertGreater(values["density"].min(), 0)
        self.assertLessEqual(values["density"].max(), 2)
        self.assertGreaterEqual(values["color"].min(), 0)

    def test_pyopenvdb_file_metadata(self):
        """The file metadata as pyopenvdb sees it: version, schema, seed, units, config TOML."""
        _, meta = vdb.readAll(str(self.path))
        self.assertIsInstance(meta["xylo:version"], str)
        self.assertTrue(meta["xylo:version"])
        self.assertEqual(meta["xylo:schema"], 1)
        self.assertEqual(meta["xylo:seed"], 5)
        self.assertEqual(meta["xylo:units"], "m")
        config = tomllib.loads(meta["xylo:config"])
        self.assertEqual(config["seed"], 5)
        self.assertEqual(config["grain"]["wavy"]["wavelength_mm"], 7)
        self.assertEqual(set(config["bake"]["grids"]), DEFAULT_GRIDS)


class GridSelection(XyloTestCase):
    """Which grids a bake writes by default and with --grids."""

    def test_default_grids_without_vessels_or_rays(self):
        """Vessels and rays off: exactly density, color, reflectance, fiber, age."""
        path, _ = self.bake(TINY)
        self.assertEqual(grid_names(path), DEFAULT_GRIDS)

    def test_vessels_add_the_vessel_grid(self):
        """Vessels on: the vessel grid is added, sparse occupancy in (0, 1]."""
        path, _ = self.bake(TINY, *VESSELS_ON)
        self.assertEqual(grid_names(path), DEFAULT_GRIDS | {"vessel"})
        grids = {g.name: g for g in vdb.readAll(str(path))[0]}
        occupancy = active_values(grids["vessel"])
        if len(occupancy):
            self.assertGreater(occupancy.min(), 0, "the vessel grid is active only where occupancy > 0")
            self.assertLessEqual(occupancy.max(), 1)

    def test_rays_add_the_ray_grid(self):
        """Rays on: the ray grid is added, occupancy in [0, 1]."""
        path, _ = self.bake(TINY, *RAYS_ON)
        self.assertEqual(grid_names(path), DEFAULT_GRIDS | {"ray"})
        grids = {g.name: g for g in vdb.readAll(str(path))[0]}
        occupancy = active_values(grids["ray"])
        if len(occupancy):
            self.assertGreaterEqual(occupancy.min(), 0)
            self.assertLessEqual(occupancy.max(), 1)

    def test_grids_option_selects_exactly(self):
        """--grids age,density writes exactly those two."""
        path, run = self.bake(TINY, "--grids", "age,density")
        self.assertEqual(grid_names(path), {"age", "density"})
        self.assertIn("2 grids", run.out)


class Overrides(XyloTestCase):
    """--set, --patch and --seed change the resolved config; later sources win."""

    def setUp(self):
        super().setUp()
        self.write("log.toml", TINY)

    def resolved(self, *args):
        return tomllib.loads(self.dry_run("log.toml", *args).out)

    def test_set_takes_effect_and_later_wins(self):
        """--set changes a key; of two --set for one key the later wins; missing tables are created."""
        self.assertEqual(self.resolved("--set", "rings.width_mm=3")["rings"]["width_mm"], 3)
        self.assertEqual(self.resolved("--set", "rings.width_mm=3", "--set", "rings.width_mm=4")["rings"]["width_mm"], 4)
        wavy = self.resolved("--set", "grain.wavy.amplitude=0.1", "--set", "grain.wavy.wavelength_mm=20")
        self.assertEqual(wavy["grain"]["wavy"], {"amplitude": 0.1, "wavelength_mm": 20, "phase": 0})
        self.assertEqual(self.resolved("--set", "vessels.kind=ring", "--set", "vessels.radius_mm=0.1",
                                       "--set", "vessels.per_mm=2")["vessels"]["kind"], "ring")

    def test_patch_takes_effect_and_later_wins(self):
        """--patch merges a fragment table by table; of two patches the later wins."""
        self.write("a.toml", "[rings]\nwidth_mm = 3\nlatewood_fraction = 0.4\n")
        self.write("b.toml", "xylo = 1\n[rings]\nwidth_mm = 4\n")
        one = self.resolved("--patch", "a.toml")["rings"]
        self.assertEqual((one["width_mm"], one["latewood_fraction"], one["years"]), (3, 0.4, 5))
        two = self.resolved("--patch", "a.toml", "--patch", "b.toml")["rings"]
        self.assertEqual((two["width_mm"], two["latewood_fraction"], two["years"]), (4, 0.4, 5))
        swapped = self.resolved("--patch", "b.toml", "--patch", "a.toml")["rings"]
        self.assertEqual(swapped["width_mm"], 3)

    def test_set_overrides_patch(self):
        """--set is applied after every --patch (docs/config.md), wherever it stands on the line."""
        self.write("a.toml", "[rings]\nwidth_mm = 3\n")
        self.assertEqual(self.resolved("--set", "rings.width_mm=4", "--patch", "a.toml")["rings"]["width_mm"], 4)

    def test_seed_option(self):
        """--seed overrides the config's seed (and a --set seed), in the dry run and in the file."""
        self.assertEqual(self.resolved("--seed", "42")["seed"], 42)
        self.assertEqual(self.resolved("--set", "seed=9", "--seed", "42")["seed"], 42)
        path, _ = self.bake(TINY, "--seed", "42")
        _, meta = vdb.readAll(str(path))
        self.assertEqual(meta["xylo:seed"], 42)
        self.assertEqual(tomllib.loads(meta["xylo:config"])["seed"], 42)

    def test_file_records_the_resolved_config(self):
        """The xylo:config metadata of a bake with --set/--patch/--voxel is the dry run's resolved config."""
        self.write("a.toml", "[rings]\nlatewood_fraction = 0.4\n")
        args = ["--patch", "a.toml", "--set", "grain.spiral=0.02", "--voxel", "0.8"]
        resolved, _, _ = dry_run_parts(self.dry_run("log.toml", *args).out)
        path, _ = self.bake(TINY, *args)
        _, meta = vdb.readAll(str(path))
        self.assertEqual(meta["xylo:config"].strip() + "\n", resolved)
        config = tomllib.loads(meta["xylo:config"])
        self.assertEqual((config["rings"]["latewood_fraction"], config["grain"]["spiral"], config["bake"]["voxel_mm"]),
                         (0.4, 0.02, 0.8))


class Atomicity(XyloTestCase):
    """The output appears only when complete; failures leave no partial or temporary file."""

    def assertRejectedKeeps(self, args, path, before):
        """`xylo bake ARGS -o PATH` exits 2 and PATH still holds the bytes `before`, alone in its folder."""
        args = ["bake", *args, "-o", f"out/{path.name}"]
        run = self.xylo(*args)
        self.assertCleanError(run, args, [])
        self.assertEqual(path.read_bytes(), before, "the existing output must stay untouched")
        self.assertFolderHolds(self.out, [path.name])

    def test_bad_config_keeps_existing_output(self):
        """Baking a bad config over a good file leaves it byte-identical."""
        path, _ = self.bake(TINY)
        before = path.read_bytes()
        self.assertRejectedKeeps(["log.toml", "--set", "rings.width_mm=-1"], path, before)
        self.assertRejectedKeeps(["log.toml", "--grids", "vessel"], path, before)

    def interrupt_slow_bake(self, after_seconds=1.5):
        """Starts the SLOW bake into out/out.vdb, sends SIGINT after a moment, returns (rc, stderr)."""
        self.write("slow.toml", SLOW)
        with tempfile.TemporaryFile() as err:
            proc = subprocess.Popen([XYLO, "bake", "slow.toml", "-o", "out/out.vdb"], cwd=self.dir,
                                    stdout=subprocess.DEVNULL, stderr=err)
            time.sleep(after_seconds)
            finished_early = proc.poll() is not None
            if not finished_early:
                proc.send_signal(signal.SIGINT)
            try:
                rc = proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
                self.fail("xylo did not stop within 30 s of SIGINT")
            err.seek(0)
            message = err.read().decode(errors="replace")
        self.assertFalse(finished_early, f"the SLOW bake ended within {after_seconds} s (exit {rc}); make it slower")
        return rc, message

    def test_sigint_leaves_nothing(self):
        """SIGINT during a few-second bake: exit 130, no output, no temporary file."""
        rc, message = self.interrupt_slow_bake()
        self.assertEqual(rc, 130, message)
        self.assertIn("interrupted", message)
        self.assertFolderHolds(self.out)

    def test_sigint_keeps_existing_output(self):
        """SIGINT during a bake over an existing file leaves that file byte-identical."""
        path, _ = self.bake(TINY)
        before = path.read_bytes()
        rc, message = self.interrupt_slow_bake()
        self.assertEqual(rc, 130, message)
        self.assertEqual(path.read_bytes(), before)
        self.assertFolderHolds(self.out, ["out.vdb"])


class InfoErrors(XyloTestCase):
    """`xylo info` on files that are not good .vdb files: exit 2, a short clear message."""

    def reject_info(self, path, *fragments):
        """Exit 2 with a short message, within 1 GB of memory and 1 MB of output (run_xylo's limits)."""
        args = ["info", path]
        run = self.xylo(*args, limit_resources=True)
        self.assertCleanError(run, args, [str(path), *fragments])
        self.assertNotIn("bad_alloc", run.err, "a small damaged file must not make xylo allocate more than 1 GB")
        return run

    def good_file(self):
        """A small good .vdb, which info reads within the same limits."""
        path, _ = self.bake(TINY)
        run = self.xylo("info", path, limit_resources=True)
        self.assertExit(run, 0, ["info", path, "(within the memory and output limits)"])
        return path

    def test_missing_file(self):
        """A path that does not exist."""
        self.reject_info("out/none.vdb", "no such file")

    def test_truncated_to_half(self):
        """A good .vdb cut to half its size."""
        data = self.good_file().read_bytes()
        half = self.write("half.vdb", "")
        half.write_bytes(data[: len(data) // 2])
        self.reject_info("half.vdb", "not a readable .vdb file")

    def test_truncated_by_one_byte(self):
        """A good .vdb missing only its last byte: no huge allocation, no huge message, every time."""
        data = self.good_file().read_bytes()
        cut = self.write("cut.vdb", "")
        cut.write_bytes(data[:-1])
        # Reading this file has given different results from run to run (a length read past
        # the end of the data), so read it a few times; each must be a clean refusal.
        outcomes = []
        for _ in range(5):
            run = self.xylo("info", "cut.vdb", limit_resources=True)
            outcomes.append((run.rc, run.err_bytes, run.err[:100]))
        # xylo's own file, cut: its digest says so before any reader is asked.
        bad = [o for o in outcomes
               if o[0] != 2 or o[1] >= 4000 or "bad_alloc" in o[2] or "cut.vdb: damaged: " not in o[2]]
        self.assertEqual(bad, [], "(exit, stderr bytes, stderr start) of the runs that did not refuse cleanly "
                                  "within 1 GB of memory and 1 MB of output (exit -25: SIGXFSZ)")

    def test_text_file(self):
        """A text file given as a .vdb."""
        self.write("notes.vdb", "this is not a volume\n")
        self.reject_info("notes.vdb", "not a readable .vdb file")


class Units(XyloTestCase):
    """--units m (default) and mm: the transform's scale and the xylo:units metadata."""

    def test_metres_and_millimetres(self):
        """A 0.5 mm voxel is 0.0005 in metres and 0.5 in mm; info reports 0.5 mm and the same bbox either way."""
        boxes = {}
        for units, scale in (("m", 0.0005), ("mm", 0.5)):
            with self.subTest(units=units):
                args = [] if units == "m" else ["--units", "mm"]
                path, _ = self.bake(TINY, "--voxel", "0.5", *args, name=f"{units}.vdb")
                grids, meta = vdb.readAll(str(path))
                self.assertEqual(meta["xylo:units"], units)
                for g in grids:
                    for size in g.transform.voxelSize():
                        self.assertTrue(math.isclose(size, scale, rel_tol=1e-12), f"{g.name}: {size} != {scale}")
                    # a plain scale: voxel centres at integer multiples of the voxel size
                    world = g.transform.indexToWorld((2, 3, -4))
                    for w, i in zip(world, (2, 3, -4)):
                        self.assertTrue(math.isclose(w, i * scale, rel_tol=1e-12, abs_tol=1e-15), world)
                info = self.info_json(path)
                self.assertEqual(info["units"], units)
                for g in info["grids"]:
                    self.assertAlmostEqual(g["voxel_mm"], 0.5, places=9)
                boxes[units] = {g["name"]: g["bbox_mm"] for g in info["grids"]}
        if len(boxes) == 2:  # both bakes went through: their boxes in mm agree
            self.assertEqual(boxes["m"].keys(), boxes["mm"].keys())
            for name, box in boxes["m"].items():
                for x, y in zip(box, boxes["mm"][name]):
                    self.assertAlmostEqual(x, y, places=6, msg=name)


class MeasuredRings(XyloTestCase):
    """A config growing its rings from a Tucson file: warnings for what was filled, the source in
    the bake's metadata, and a malformed file refused with its line."""
    RWL = ("%-8s%4d" % ("CORE1", 1990) + "".join("%6d" % v for v in (120, 85, 0, 140, 99, 999)) + "\n")

    def test_a_series_grows_the_rings_and_the_bake_says_where_from(self):
        self.write("site.rwl", self.RWL)
        log = TINY.replace("years = 5\nwidth_mm = 2\n", 'series = "site.rwl"\n')
        path, run = self.bake(log, "--grids", "age")
        self.assertIn("missing ring (width 0) in 1992", run.err)
        _, meta = vdb.readAll(str(path))
        # the radius the widths grow: their sum, 4.4499… mm in floating point, to 0.1 mm
        self.assertEqual(meta["xylo:rings"], "site.rwl, core CORE1, 1990–1994 (5 rings, 0.01 mm units, radius 4.4 mm)")
        self.assertIn("rings: site.rwl, core CORE1, 1990–1994", run.out)  # and the summary says so
        self.assertIn("widths_mm = [1.2, 0.85, 0.01, 1.4, 0.99]", meta["xylo:config"])
        ages = active_values(vdb.read(str(path), "age"))
        self.assertLessEqual(ages.max(), 5.0)
        # The series' file elsewhere: relative to the config, not to the working folder.
        (self.dir / "sub").mkdir()
        self.write("sub/log.toml", log.replace("site.rwl", "../site.rwl"))
        run = self.xylo("bake", "sub/log.toml", "--dry-run")
        self.assertExit(run, 0)

    def test_a_malformed_series_is_refused_with_its_line(self):
        self.write("site.rwl", self.RWL + "CORE1   1995   1x0   999\n")
        self.write("log.toml", TINY.replace("years = 5\nwidth_mm = 2\n", 'series = "site.rwl"\nseries_id = "CORE1"\n'))
        self.assertRejected(["log.toml"], "rings.series", "site.rwl:2:", '"1x0"')
        self.write("log.toml", TINY.replace("years = 5\nwidth_mm = 2\n", 'series = "site.rwl"\nseries_id = "CORE9"\n'))
        self.write("site.rwl", self.RWL)
        self.assertRejected(["log.toml"], "no core CORE9; it has CORE1")


class Species(XyloTestCase):
    """Every species preset bakes and slices (a small block), as --species and as a config's key."""

    def names(self):
        run = self.xylo("species")
        self.assertExit(run, 0, ["species"])
        return [line.split()[0] for line in run.out.splitlines() if line.strip()]

    def test_every_preset_bakes_and_slices(self):
        names = self.names()
        self.assertGreaterEqual(len(names), 14)
        kinds = {re.split(r"\s{2,}", line)[1] for line in self.xylo("species").out.splitlines() if line.strip()}
        for kind in ("ring-porous hardwood", "semi-ring-porous hardwood", "diffuse-porous hardwood", "softwood",
                     "interlocked tropical hardwood"):
            self.assertTrue(any(kind in k for k in kinds), kind)
        for name in names:
            with self.subTest(species=name):
                args = ["bake", "--species", name, "--region", "20,50,-4,28,54,4", "--voxel", "0.5",
                        "-o", f"out/{name}.vdb", "-q"]
                run = self.xylo(*args)
                self.assertExit(run, 0, args)
                grids = grid_names(self.out / f"{name}.vdb")
                self.assertEqual("vessel" in grids, name not in ("sugi", "hinoki", "scots-pine", "norway-spruce"))
                _, meta = vdb.readAll(str(self.out / f"{name}.vdb"))
                self.assertIn("grown from the species preset " + name, meta["xylo:config"])
                self.write(f"{name}.toml", f'xylo = 1\nspecies = "{name}"\n[log]\nlength_mm = 100\n[rings]\nyears = 20\n')
                args = ["slice", f"{name}.toml", "--preset", "radial", "--height", "50", "--size", "30,10", "--px", "60",
                        "-o", f"out/{name}.exr", "-q"]
                run = self.xylo(*args)
                self.assertExit(run, 0, args)
                self.assertTrue((self.out / f"{name}.exr").stat().st_size > 0)

    def test_a_config_overrides_its_species_and_unknown_names_get_the_nearest(self):
        path, _ = self.bake('xylo = 1\nspecies = "white-oak"\n[log]\nlength_mm = 10\n[rings]\nyears = 5\nwidth_mm = 4\n'
                            '[bake]\nvoxel_mm = 1\n')
        _, meta = vdb.readAll(str(path))
        self.assertIn("width_mm = 4.0", meta["xylo:config"])   # the config's
        self.assertIn("per_mm = 6.9", meta["xylo:config"])     # the species'
        path.unlink()
        self.assertRejected([str(self.write("x.toml", 'xylo = 1\nspecies = "whiteoak"\n'))], "species", "did you mean white-oak?")
        run = self.xylo("bake", "--species", "sugy", "--dry-run")
        self.assertCleanError(run, ["bake", "--species", "sugy"], ["did you mean sugi?"])
        run = self.xylo("species", "hinoki")
        self.assertExit(run, 0)
        self.assertIn("[S11]", run.out)  # the preset with its sources


class Renderers(XyloTestCase):
    """The grids where people render them: NanoVDB files for GPU renderers, OpenVDB's vdb_render."""

    LOG = TINY.replace("length_mm = 10", "length_mm = 20").replace("voxel_mm = 1", "voxel_mm = 0.5")

    def test_bake_nanovdb_writes_the_grids_beside_the_vdb(self):
        path, run = self.bake(self.LOG, "--nanovdb", "--report", "report.json")
        nano = self.out / "out.nvdb"
        self.assertTrue(nano.exists())
        self.assertIn("out.nvdb: 5 grids as NanoVDB", run.out)
        self.assertEqual(nano.read_bytes()[:7], b"NanoVDB")  # the segment header's magic number
        report = json.loads((self.dir / "report.json").read_text())
        self.assertEqual(report["nanovdb"]["grids"], ["density", "color", "reflectance", "fiber", "age"])
        self.assertEqual(report["nanovdb"]["bytes"], nano.stat().st_size)
        # xylo convert: a .vdb's grids, or some of them, as NanoVDB.
        args = ["convert", str(path), "-o", "out/some.nvdb", "--grids", "density,age", "--stats", "all"]
        run = self.xylo(*args)
        self.assertExit(run, 0, args)
        self.assertIn("2 grids as NanoVDB", run.out)
        self.assertLess((self.out / "some.nvdb").stat().st_size, nano.stat().st_size)
        for args, fragments in (
                (["convert", str(path), "-o", "out/x.vdb"], ["ending in .nvdb"]),
                (["convert", str(path), "-o", "out/x.nvdb", "--grids", "density,colour"],
                 ["has no grid colour", "it has density, color"]),
                (["convert", "missing.vdb", "-o", "out/x.nvdb"], ["missing.vdb"]),
                (["convert", str(path), "-o", "out/x.nvdb", "--stats", "mean"], ["--stats", "mean"])):
            with self.subTest(args=args):
                self.assertCleanError(self.xylo(*args), args, fragments)
        self.assertFolderHolds(self.out, ["out.vdb", "out.nvdb", "some.nvdb"])

    def test_up_z_stands_the_log_upright_and_is_recorded(self):
        self.assertRejected([str(self.write("log.toml", self.LOG)), "--up", "x"], '--up: expected y', 'got "x"')
        path, _ = self.bake(self.LOG, "--up", "z")
        grids, meta = vdb.readAll(str(path))
        self.assertEqual(meta["xylo:up"], "z")
        density = next(g for g in grids if g.name == "density")
        along = density.transform.indexToWorld((0, 1, 0))
        self.assertAlmostEqual(along[2], 0.0005, places=12)  # the tree's axis: world +z
        info = self.info_json(path)
        box = next(g for g in info["grids"] if g["name"] == "density")["bbox_mm"]
        self.assertAlmostEqual(box[5] - box[2], 20.0, places=6)  # the log's 20 mm run along z

    def test_python_openvdb_reads_what_xylo_sample_gives(self):
        # The README's python3-openvdb example: fibre and growth time at voxels of a bake, read with
        # pyopenvdb, against `xylo sample` of the config at those voxels' centres with the bake's
        # voxel footprint (the field as the bake evaluated it) and of the .vdb itself. The centre
        # goes through metres and back (~1e-16 mm), so 1e-6 holds the floats.
        path, _ = self.bake(GRAIN)
        grids, meta = vdb.readAll(str(path))
        g = {x.name: x for x in grids}
        voxels = [(3, 8, -2), (-6, 14, 5), (10, 3, 0), (0, 19, -9)]
        at = []
        for ijk in voxels:
            self.assertTrue(g["age"].getConstAccessor().isValueOn(ijk), ijk)
            at += ["--at", ",".join(repr(c * 1000) for c in g["age"].transform.indexToWorld(ijk))]
        for source, extra in ((self.dir / "log.toml", ["--voxel", "0.5"]), (path, [])):
            args = ["sample", str(source), *at, *extra]
            run = self.xylo(*args)
            self.assertExit(run, 0, args)
            sampled = json.loads(run.out)
            self.assertEqual(len(sampled), len(voxels))
            for ijk, s in zip(voxels, sampled):
                self.assertTrue(s["inside"])
                self.assertAlmostEqual(s["age"], g["age"].getConstAccessor().getValue(ijk), delta=1e-6)
                fiber = g["fiber"].getConstAccessor().getValue(ijk)
                for k in range(3):
                    self.assertAlmostEqual(s["fiber"][k], fiber[k], delta=1e-6)
        self.assertGreater(max(abs(f) for f in g["fiber"].getConstAccessor().getValue(voxels[0])[::2]), 0.01)
        args = ["sample", str(path)]
        self.assertCleanError(self.xylo(*args), args, ["expected --at x,y,z"])

    @unittest.skipUnless(shutil.which("vdb_render"), "vdb_render not installed (Debian's libopenvdb-tools)")
    def test_vdb_render_renders_the_density(self):
        # The README's recipe: the camera 6 cm in front of the 20 mm log (grids in metres), a light
        # from the camera's side (vdb_render's own comes from +x, which leaves the rest in shadow).
        path, _ = self.bake(self.LOG)
        image = self.dir / "density.ppm"
        args = ["vdb_render", str(path), str(image), "-name", "density", "-translate", "0,0.01,0.06",
                "-lookat", "0,0.01,0", "-res", "96x96", "-absorb", "200,200,200", "-scatter", "300,300,300",
                "-light", "0,0,1,0.7,0.7,0.7", "-cpus", "1"]
        r = subprocess.run(args, capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        from PIL import Image
        grey = Image.open(image).convert("L")
        lit = sum(1 for p in grey.getdata() if p > 10) / (96 * 96)
        # The log's silhouette (19 x 20 mm) seen through the 44.8° field of view: between its size
        # at the log's axis (6 cm away) and at its front (5.05 cm); 10 % either way for the edges.
        frame = lambda d: 2 * d * math.tan(math.radians(44.8 / 2))
        low, high = 0.019 * 0.020 / frame(0.06) ** 2, 0.019 * 0.020 / frame(0.0505) ** 2
        self.assertGreater(lit, 0.9 * low)
        self.assertLess(lit, 1.1 * high)
        self.assertEqual(grey.getpixel((0, 0)), 0)  # the background stays black



class Help(XyloTestCase):
    """What `xylo` and `xylo CMD --help` say: the overview for a bare `xylo`, option values named
    for what they are (no CLI11 C++ types), the exit codes in every help."""

    COMMANDS = ["bake", "info", "slice", "fit", "cut", "convert", "sample", "species", "knots", "verify", "plan", "merge"]

    def test_a_bare_xylo_prints_the_overview(self):
        run = self.xylo()
        self.assertExit(run, 0)
        self.assertIn("Subcommands:", run.out)
        for c in self.COMMANDS:
            self.assertRegex(run.out, rf"\n  {c} ")
        self.assertIn("Exit codes: 0 done; 1 a runtime failure", run.out)
        self.assertEqual(run.err, "")

    def test_every_option_names_its_value_and_the_exit_codes_are_there(self):
        for c in self.COMMANDS:
            run = self.xylo(c, "--help")
            self.assertExit(run, 0, [c, "--help"])
            if c == "verify":  # its exit code is its verdict
                self.assertIn("Exit codes: 0 every file verified; 1 some unverifiable", run.out)
            else:
                self.assertIn("Exit codes: 0 done; 1 a runtime failure", run.out, c)
                self.assertIn("130 interrupted", run.out, c)
            for line in run.out.splitlines():
                if not line.startswith("  ") or not line.strip():
                    continue
                spec = re.split(r"\s{2,}", line.strip())[0]  # the option and its value, before the help
                self.assertNotRegex(spec, r"\b(TEXT|INT|UINT|FLOAT|NUMBER|BOOLEAN)\b|:[A-Z{]", f"xylo {c} --help: {line}")
        bake = self.xylo("bake", "--help").out
        for expected in ("--voxel MM", "--region X0,Y0,Z0,X1,Y1,Z1", "--seed N", "--threads N", "--units m|mm",
                         "-o,--output FILE.vdb"):
            self.assertIn(expected, bake)
        self.assertIn("--up UX,UY,UZ", self.xylo("slice", "--help").out)  # a name meaning another thing there


class InfoBrief(XyloTestCase):
    def test_a_line_per_grid_and_it_ends_on_the_config_it_names(self):
        # What scripts/setup.sh shows a newcomer: no config text, no heading left hanging.
        path, _ = self.bake(TINY)
        run = self.xylo("info", "--brief", path)
        self.assertExit(run, 0)
        lines = run.out.rstrip("\n").split("\n")
        names = sorted(grid_names(path))
        grid_lines = [l for l in lines if re.match(r"  [a-z]+ +(float|vec3s), \d+ voxels of ", l)]
        self.assertEqual(sorted(l.split()[0] for l in grid_lines), names)
        self.assertRegex(lines[-1], r"^  xylo:config: the resolved config it was baked from \(\d+ lines; xylo info ")
        self.assertNotIn("[rings]", run.out)
        self.assertIn("integrity: verified", lines[1])


class ConfigSourcesEverywhere(XyloTestCase):
    """Every command that takes a config takes the same sources: a preset alone (--species), as
    `xylo bake` does, over the default's log — and --set on top of it."""

    def test_a_preset_alone_in_every_command_that_takes_a_config(self):
        cases = [
            ["bake", "--species", "scots-pine", "--dry-run"],
            ["plan", "--species", "scots-pine", "--no-calibrate", "--voxel", "2"],
            ["knots", "--species", "scots-pine"],
            ["sample", "--species", "scots-pine", "--at", "10,100,0"],
            ["slice", "--species", "scots-pine", "--preset", "end", "--px", "16", "-o", "out/s.exr"],
        ]
        for args in cases:
            run = self.xylo(*args, "--set", "seed=9")
            self.assertExit(run, 0, args)
        self.assertIn("scots-pine on the default log", self.xylo("knots", "--species", "scots-pine").out)
        sample = json.loads(self.xylo("sample", "--species", "scots-pine", "--at", "10,100,0").out)[0]
        self.assertNotIn("vessel", sample)  # a softwood: the preset is what was sampled
        self.assertTrue(sample["inside"])

if __name__ == "__main__":
    unittest.main()
