"""The bad-input matrix (docs/bad-input.md), run as written (issue 17).

Each table row of the document is a case: a command (in backquotes, `xylo ...`), the exit code
it must give and a text its standard error (or, for exit 0, its output) must contain. The
files the commands name are made here (FILES below, and a small bake, a face picture and a
cube); each row runs in a fresh copy of them, and a refused command must leave that folder
exactly as it was: no file written, none changed (the good `out.vdb` among them), no temporary.
So the document cannot drift from what xylo does: a row that no longer holds fails here.

Run with Debian's interpreter:
  XYLO_BIN=$PWD/build/tools/xylo PYTHONPATH=tests/cli /usr/bin/python3 -m unittest -v test_bad_input
"""

import hashlib
import re
import shlex
import shutil
import subprocess
import tempfile
import unittest
from pathlib import Path

from cli_util import png_rgb, xylo_binary

DOC = Path(__file__).resolve().parents[2] / "docs" / "bad-input.md"

GOOD = "xylo = 1\nseed = 3\n\n[log]\nlength_mm = 10\n\n[rings]\nyears = 3\n\n[bake]\nvoxel_mm = 1\n"


def config_with(section, line):
    return f"xylo = 1\n[{section}]\n{line}\n"


def rings_config(series):
    return f'xylo = 1\n[log]\nlength_mm = 10\n[rings]\nseries = "{series}"\n[bake]\nvoxel_mm = 1\n'


CUBE_POINTS = [(0, 0, 0), (10, 0, 0), (10, 10, 0), (0, 10, 0), (0, 0, 10), (10, 0, 10), (10, 10, 10), (0, 10, 10)]
CUBE_FACES = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
              (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]


def obj(points=CUBE_POINTS, faces=CUBE_FACES):
    return "".join(f"v {x} {y} {z}\n" for x, y, z in points) + "".join(f"f {a+1} {b+1} {c+1}\n" for a, b, c in faces)


def cube_with(corner):
    """The cube with its last corner moved to `corner` (text, so that nan and inf can be written)."""
    return obj().replace("v 0 10 10\n", f"v {corner}\n")


PROFILE = "y_mm,angle_deg\n" + "".join(f"{2 * i},{(i % 7) - 3}\n" for i in range(40))

# name -> text or bytes; a name ending in "/" is a folder.
FILES = {
    "good.toml": GOOD,
    "m-empty.json": "",
    "m-truncated.json": '{"format": "xylo-shard-manifest", "version"',
    "m-other.json": '{"a": 1}\n',
    "m-version.json": '{"format": "xylo-shard-manifest", "version": 2}\n',
    "m-no-config.json": '{"format": "xylo-shard-manifest", "version": 1}\n',
    "m-folder.json/": None,
    "nan.toml": config_with("bake", "voxel_mm = nan"),
    "inf.toml": config_with("bake", "voxel_mm = inf"),
    "minus-inf.toml": config_with("bake", "voxel_mm = -inf"),
    "zero.toml": config_with("bake", "voxel_mm = 0"),
    "negative.toml": config_with("bake", "voxel_mm = -1"),
    "huge.toml": config_with("log", "length_mm = 1e300"),
    "tiny.toml": config_with("bake", "voxel_mm = 1e-9"),
    "empty.toml": "",
    "truncated.toml": "xylo = 1\n[rings]\nwidth_mm = [1, 2",
    "wrong-type.toml": config_with("bake", 'voxel_mm = "fine"'),
    "unknown-key.toml": config_with("bake", "voxle_mm = 0.5"),
    "folder.toml/": None,
    "é dir/": None,
    "é dir/bois ç.toml": GOOD,
    # ring widths, each named by a config rings-NAME.toml
    "rw-nan.csv": "year,A\n1990,1.2\n1991,nan\n1992,1.1\n",
    "rw-inf.csv": "year,A\n1990,1.2\n1991,inf\n",
    "rw-zero.csv": "year,A\n1990,1.2\n1991,0\n1992,1.1\n",
    "rw-negative.csv": "year,A\n1990,1.2\n1991,-1\n",
    "rw-huge.csv": "year,A\n1990,1.2\n1991,1e300\n",
    "rw-wrong-type.csv": "year,A\n1990,1.2\n1991,wide\n",
    "rw-empty.rwl": "",
    "rw-truncated.rwl": "FINE01  1990  1205   999  14",
    "rw-no-stop.rwl": "FINE01  1990  1205  1100  1400   850  1010\n",
    "rw-folder.rwl/": None,
    # profiles for fit
    "good.csv": PROFILE,
    "p-nan.csv": "y_mm,angle_deg\n0,1\n10,nan\n",
    "p-inf.csv": "y_mm,angle_deg\n0,1\n10,inf\n",
    "p-zero-weight.csv": "y_mm,angle_deg,weight\n0,1,0\n10,2,1\n",
    "p-negative-weight.csv": "y_mm,angle_deg,weight\n0,1,-1\n10,2,1\n",
    "p-huge.csv": "y_mm,angle_deg\n0,1e300\n10,2\n",
    "p-empty.csv": "",
    "p-truncated.csv": "y_mm,angle_deg\n0,1\n10,",
    "p-wrong-type.csv": "y_mm,angle_deg\n0,one\n",
    "p-unknown-column.csv": "y_mm,angle_dg\n0,1\n",
    "p-folder.csv/": None,
    # images for fit --image
    "empty.png": b"",
    "text.png": "not a picture\n",
    "random.exr": bytes((i * 97 + 13) % 256 for i in range(300)),
    "picture.jpg": b"\xff\xd8\xff\xe0" + bytes(100),
    "img-folder.png/": None,
    # meshes for cut
    "cube.obj": obj(),
    "nan.obj": cube_with("nan 10 10"),
    "inf.obj": cube_with("inf 10 10"),
    "huge.obj": cube_with("1e300 10 10"),
    "flat.obj": obj([(x, y, 0) for x, y, _ in CUBE_POINTS]),
    "empty.obj": "",
    "bad-index.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n",
    "open.obj": obj(faces=CUBE_FACES[:-1]),
    "cube.xyz": obj(),
    "bad-node.gltf": '{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [8]}], "nodes": [{}]}',
    "mesh-folder.obj/": None,
    # .vdb files (the good one, out.vdb, is baked below)
    "empty.vdb": b"",
    "random.vdb": bytes((i * 131 + 7) % 256 for i in range(3000)),
    "vdb-folder.vdb/": None,
}
for name in ["nan", "inf", "zero", "negative", "huge", "wrong-type"]:
    FILES[f"rings-{name}.toml"] = rings_config(f"rw-{name}.csv")
for name in ["empty", "truncated", "no-stop", "folder"]:
    FILES[f"rings-{name}.toml"] = rings_config(f"rw-{name}.rwl")
FILES["rings-missing.toml"] = rings_config("rw-none.rwl")
# knots (issue 19)
FILES["knots-no-spacing.toml"] = config_with("knots", 'placement = "whorls"')
FILES["knots-placement.toml"] = config_with("knots", 'placement = "spiral"')
FILES["knots-rate-nan.toml"] = config_with("knots", 'placement = "scattered"\nper_m = 2\nradius_per_year_mm = nan')
FILES["knots-branch-table.toml"] = "xylo = 1\n[knots.branch]\ny_mm = 5\nazimuth_deg = 0\n"
FILES["knots-branch-no-y.toml"] = "xylo = 1\n[[knots.branch]]\nazimuth_deg = 0\n"
FILES["knots-branch-typo.toml"] = "xylo = 1\n[[knots.branch]]\ny_mm = 5\nazimuth_deg = 0\nrise_mm = 2\n"
FILES["knots-too-many.toml"] = ("xylo = 1\n[log]\nlength_mm = 100000\n[knots]\nplacement = \"whorls\"\n"
                                "whorl_spacing_mm = 0.5\n")


def binary_stl(triangles, claimed):
    import struct
    body = b"".join(struct.pack("<12fH", *([0.0] * 3), *[c for p in t for c in p], 0) for t in triangles)
    return bytes(80) + struct.pack("<I", claimed) + body


def rows(text):
    """(section, case, command, exit, expected) for every table row with a `xylo ...` command."""
    section = ""
    for line in text.splitlines():
        if line.startswith("## "):
            section = line[3:].strip()
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if len(cells) < 4:
            continue
        m = re.fullmatch(r"`(xylo [^`]*)`", cells[1])
        if not m:
            continue
        expected = cells[3]
        e = re.fullmatch(r"`(.*)`", expected)
        yield section, cells[0], m.group(1), int(cells[2]), (e.group(1) if e else None)


def snapshot(folder):
    return {str(p.relative_to(folder)): (hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "/")
            for p in sorted(folder.rglob("*"))}


class BadInput(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.xylo = xylo_binary()
        cls.tmp = tempfile.TemporaryDirectory(prefix="xylo-bad-input-")
        base = cls.base = Path(cls.tmp.name) / "files"
        base.mkdir()
        for name, content in FILES.items():
            p = base / name
            if name.endswith("/"):
                p.mkdir(parents=True, exist_ok=True)
            else:
                p.parent.mkdir(parents=True, exist_ok=True)
                p.write_bytes(content.encode() if isinstance(content, str) else content)
        tri = [[CUBE_POINTS[i] for i in f] for f in CUBE_FACES]
        (base / "truncated.stl").write_bytes(binary_stl(tri, 12)[:300])

        def run(*args):
            r = subprocess.run([cls.xylo, *args], cwd=base, capture_output=True, text=True, timeout=120)
            assert r.returncode == 0, r.stderr
        run("bake", "good.toml", "-o", "out.vdb", "-q")
        run("slice", "good.toml", "--preset", "tangential", "--px", "48", "--png", "face.png", "-q")
        good = (base / "out.vdb").read_bytes()
        (base / "truncated.vdb").write_bytes(good[: len(good) // 2])
        flipped = bytearray(good)
        flipped[len(good) // 2] ^= 0x10
        (base / "flipped.vdb").write_bytes(bytes(flipped))
        (base / "truncated.png").write_bytes((base / "face.png").read_bytes()[:100])
        # Block photos (fit --block): square faces without ring maps, one face, a map of another size.
        for d in ("cube-one", "cube-two", "cube-flat", "cube-badmap"):
            (base / d).mkdir()
        run("slice", "good.toml", "--preset", "tangential", "--size", "8,8", "--px", "32", "--png", "cube-two/A_col.png", "-q")
        square = (base / "cube-two" / "A_col.png").read_bytes()
        for f in ("cube-two/B_col.png", "cube-one/A_col.png", "cube-badmap/A_col.png", "cube-badmap/B_col.png"):
            (base / f).write_bytes(square)
        (base / "cube-badmap" / "A_rings.png").write_bytes((base / "face.png").read_bytes())
        flat = png_rgb(32, 32, (150, 110, 80))
        for f in ("cube-flat/A_col.png", "cube-flat/B_col.png"):
            (base / f).write_bytes(flat)
        import pyopenvdb as openvdb  # another tool's file: no xylo hash
        grid = openvdb.FloatGrid()
        grid.name = "density"
        grid.fill((0, 0, 0), (3, 3, 3), 1.0)
        openvdb.write(str(base / "other.vdb"), grids=[grid])
        cls.cases = list(rows(DOC.read_text(encoding="utf-8")))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_the_document_has_its_rows(self):
        sections = {s for s, *_ in self.cases}
        self.assertGreaterEqual(len(self.cases), 80)
        self.assertGreaterEqual(len(sections), 8, sections)

    def test_every_row_holds(self):
        failures = []
        for n, (section, case, command, code, expected) in enumerate(self.cases):
            work = Path(self.tmp.name) / f"row-{n}"
            shutil.copytree(self.base, work, symlinks=True)
            before = snapshot(work)
            args = shlex.split(command)
            r = subprocess.run([self.xylo, *args[1:]], cwd=work, capture_output=True, text=True, timeout=300)
            said = r.stdout + r.stderr  # `xylo verify` reports on standard output
            where = f"{section} / {case}: `{command}`"
            if r.returncode != code:
                failures.append(f"{where}: exit {r.returncode}, expected {code}\n    {said.strip()[:300]}")
            elif expected is not None and expected not in said:
                failures.append(f"{where}: expected the text\n    {expected}\n  got\n    {said.strip()[:300]}")
            elif code != 0 and snapshot(work) != before:
                after = snapshot(work)
                changed = sorted(set(before.items()) ^ set(after.items()))
                failures.append(f"{where}: refused, but the folder changed: {changed[:4]}")
            shutil.rmtree(work)
        self.assertEqual(failures, [], f"{len(failures)} of {len(self.cases)} rows do not hold:\n" + "\n".join(failures))
        print(f"\n{len(self.cases)} rows of {DOC.name} hold")


if __name__ == "__main__":
    unittest.main()
