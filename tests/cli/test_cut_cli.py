"""`xylo cut` through the real binary: the chair of configs/furniture end to end (part grids, their
frame, metadata and surface, cutlist.json, the layout), and refusals that leave nothing behind."""

import json
import math
import re
import os
import shutil
import struct
import subprocess
import tempfile
import unittest
from pathlib import Path

try:
    import pyopenvdb as openvdb
except ImportError as e:  # the pyenv python3 on PATH does not see Debian's packages
    raise ImportError(f"{e}: run this suite with /usr/bin/python3 (Debian's python3-openvdb)")

from cli_util import png_size, run_xylo, xylo_binary

XYLO = xylo_binary()
ROOT = Path(__file__).resolve().parents[2]
FURNITURE = ROOT / "configs" / "furniture"

# The furniture log, smaller and plainer for speed: 60 rings, no vessels or rays.
LOG = """xylo = 1
seed = 5
[log]
length_mm = 1000
[rings]
years = 70
width_mm = 3.6
fluctuation = 0.04
fluctuation_years = 6
[grain]
spiral = 0.01
[bake]
voxel_mm = 2
"""


def box_obj(path, lo, hi, double_sided=False, drop_face=False):
    pts = [(hi[0] if c & 1 else lo[0], hi[1] if c & 2 else lo[1], hi[2] if c & 4 else lo[2]) for c in range(8)]
    quads = [(0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)]
    if drop_face:
        quads = quads[:-1]
    with open(path, "w") as f:
        for p in pts:
            f.write("v %g %g %g\n" % p)
        for q in quads:
            f.write("f %d %d %d %d\n" % tuple(i + 1 for i in q))
            if double_sided:
                f.write("f %d %d %d %d\n" % tuple(i + 1 for i in reversed(q)))


class CutCli(unittest.TestCase):
    def setUp(self):
        self.tmp = Path(tempfile.mkdtemp(prefix="xylo_cut_cli_"))
        self.log = self.tmp / "log.toml"
        self.log.write_text(LOG)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def run_xylo(self, *args):
        return run_xylo(*args)

    def test_the_chair_is_cut_into_part_grids_with_its_cutting_list_and_layout(self):
        out = self.tmp / "chair"
        layout = self.tmp / "layout.png"
        r = self.run_xylo("cut", self.log, "--cutlist", FURNITURE / "chair.toml", "-o", out, "--layout", layout,
                          "--grids", "density,age,fiber", "--outputs", "vdb")
        self.assertEqual(r.returncode, 0, r.stderr)
        cut = json.loads((out / "cutlist.json").read_text())
        names = [p["name"] for p in cut["parts"]]
        self.assertEqual(sorted(names), sorted(["legs", "legs-2", "legs-3", "legs-4", "rails", "rails-2", "rails-3",
                                                "rails-4", "seat", "back", "back-2", "back-3", "back-4", "back-5"]))
        self.assertEqual(png_size(layout), (1500, 820))
        by = {p["name"]: p for p in cut["parts"]}
        # The cutting list's sawing patterns are kept; parts it does not name are flat-sawn.
        self.assertEqual(by["legs"]["sawing"], "quarter")
        self.assertEqual(by["back-3"]["sawing"], "rift")
        self.assertEqual(by["rails"]["sawing"], "flat")
        self.assertAlmostEqual(by["seat"]["height_mm"], 260, places=6)
        for p in cut["parts"]:
            # Volume of the active voxels against the mesh's: within the shell of half a voxel
            # diagonal (area × √3/2 × 2 mm; the largest part's area is under 0.45 m²).
            self.assertLess(abs(p["voxel_volume_mm3"] - p["volume_mm3"]), 0.5 * 0.45e6 * math.sqrt(3) / 2 * 2)
            self.assertGreater(p["mass_kg"], 0)
            self.assertTrue((out / p["file"]).is_file())
        # The seat's grid: the same grids as a bake plus `surface`, in metres, in the part's frame
        # (the chair's: the seat spans x in [-210, 210], y in [440, 462], z in [-200, 200] mm).
        seat = str(out / by["seat"]["file"])
        grids = openvdb.readAllGridMetadata(seat)
        self.assertEqual(sorted(g.name for g in grids), ["age", "density", "fiber", "surface"])
        meta = openvdb.readMetadata(seat)
        self.assertEqual(meta["xylo:part"], "seat")
        self.assertEqual(meta["xylo:frame"], "part")
        self.assertEqual(meta["xylo:sawing"], "flat")
        surface = openvdb.read(seat, "surface")
        self.assertEqual(surface.gridClass, openvdb.GridClass.LEVEL_SET)
        inside, outside = (5, 225, 5), (5, 235, 5)  # 2 mm voxels: (10, 450, 10) and (10, 470, 10) mm
        self.assertLess(surface.getConstAccessor().getValue(inside), 0)
        self.assertGreater(surface.getConstAccessor().getValue(outside), 0)
        density = openvdb.read(seat, "density").getConstAccessor()
        self.assertTrue(density.isValueOn(inside))
        self.assertFalse(density.isValueOn(outside))
        # The seat's longest side (x) runs along the tree axis: the fibre in its frame is about ±x.
        f = openvdb.read(seat, "fiber").getConstAccessor().getValue(inside)
        self.assertGreater(abs(f[0]), 0.99)
        self.assertIn("cut 14 parts", r.stdout)

    def test_a_part_is_written_as_a_tetrahedral_mesh_with_its_material_axes(self):
        mesh = self.tmp / "rail.obj"
        box_obj(mesh, (0, 0, 0), (24, 300, 18))
        out = self.tmp / "out"
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", out, "--outputs", "tet", "--tet-size", "6")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(sorted(p.name for p in out.iterdir()), ["cutlist.json", "rail.inp", "rail.vtu"])
        fe = json.loads((out / "cutlist.json").read_text())["parts"][0]["fe"]
        self.assertEqual(fe["element_type"], "C3D10")
        self.assertAlmostEqual(fe["volume_mm3"], 24 * 300 * 18, delta=1e-6 * 24 * 300 * 18)
        # meshio (Debian's) reads the .vtu: the elements, and L, R, T orthonormal in each.
        check = subprocess.run(["/usr/bin/python3", "-c", """
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
n = sum(len(c.data) for c in m.cells)
L, R, T = (np.concatenate(m.cell_data[k]) for k in ("L", "R", "T"))
assert n == int(sys.argv[2]), (n, sys.argv[2])
for a in (L, R, T):
    assert np.allclose(np.linalg.norm(a, axis=1), 1, atol=1e-6)
assert np.allclose(np.einsum('ij,ij->i', L, R), 0, atol=1e-6)
assert np.allclose(np.cross(L, R), T, atol=1e-6)
# straight-ish grain along the rail's length (y of its frame, the tree axis)
assert np.all(np.abs(L[:, 1]) > 0.99)
print(n)
""", str(out / "rail.vtu"), str(fe["elements"])], capture_output=True, text=True)
        self.assertEqual(check.returncode, 0, check.stderr)
        inp = (out / "rail.inp").read_text()
        for words in ("*NODE", "*ELEMENT, TYPE=C3D10", "*ELASTIC, TYPE=ENGINEERING CONSTANTS", "*ORIENTATION",
                      "*SOLID SECTION"):
            self.assertIn(words, inp)
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", self.tmp / "q", "--outputs", "tet", "--tet-quality", "1.05")
        self.assertEqual(r.returncode, 2)
        self.assertIn("--tet-quality: expected a radius-edge bound of 1.1 or more", r.stderr)
        self.assertFalse((self.tmp / "q").exists())
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", out, "--outputs", "vdb,stl")
        self.assertEqual(r.returncode, 2)
        self.assertIn('--outputs: expected some of vdb, glb, obj, exr, tet (comma-separated), got "stl"', r.stderr)

    def test_a_part_is_written_as_a_textured_glb_the_validator_accepts(self):
        mesh = self.tmp / "rail.obj"
        box_obj(mesh, (0, 0, 0), (24, 300, 18))
        out = self.tmp / "out"
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", out, "--outputs", "glb", "--texels-per-mm", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(sorted(p.name for p in out.iterdir()), ["cutlist.json", "rail.glb"])
        v = subprocess.run(["node", str(Path(__file__).resolve().parents[1] / "validate_gltf.js"), str(out / "rail.glb")],
                           capture_output=True, text=True)
        self.assertEqual(v.returncode, 0, v.stderr)
        errors, warnings, _ = map(int, v.stdout.split()[:3])
        self.assertEqual((errors, warnings), (0, 0), v.stderr)
        self.assertIn("KHR_materials_anisotropy", v.stdout)
        # A texture over the cap is refused with the resolution that fits.
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", self.tmp / "big", "--outputs", "glb",
                          "--texels-per-mm", "100")
        self.assertEqual(r.returncode, 2)
        self.assertIn("would fit", r.stderr)

    def test_a_mesh_with_its_own_uvs_is_written_as_obj_and_maps_on_them(self):
        # A 2.4 x 30 x 1.8 cm rail in centimetres with a UV cell per face (a 3 x 2 grid).
        lo, hi = (0, 0, 0), (2.4, 30, 1.8)
        pts = [(hi[0] if c & 1 else lo[0], hi[1] if c & 2 else lo[1], hi[2] if c & 4 else lo[2]) for c in range(8)]
        quads = [(0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)]
        corner_uv = [(0.05, 0.05), (0.95, 0.05), (0.95, 0.95), (0.05, 0.95)]

        def write(path, tile=1.0):
            with open(path, "w") as f:
                for p in pts:
                    f.write("v %g %g %g\n" % p)
                for i, q in enumerate(quads):
                    col, row = i % 3, i // 3
                    for u, v in corner_uv:
                        f.write("vt %g %g\n" % (tile * (col + u) / 3, (row + v) / 2))
                    f.write("f " + " ".join("%d/%d" % (q[k] + 1, 4 * i + k + 1) for k in range(4)) + "\n")
            return {round(tile * (i % 3 + u) / 3, 6) for i in range(6) for u, _ in corner_uv}

        mesh = self.tmp / "rail.obj"
        us = write(mesh)
        out = self.tmp / "out"
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "--mesh-units", "cm", "-o", out, "--outputs", "obj,exr")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(sorted(p.name for p in out.iterdir()),
                         ["cutlist.json", "rail-maps.exr", "rail-roughness.png", "rail.mtl", "rail.obj", "rail.png"])
        self.assertIn("on the mesh's own UVs", r.stdout + r.stderr)
        listed = json.loads((out / "cutlist.json").read_text())["parts"][0]
        self.assertEqual(listed["uvs"], "own")
        self.assertEqual(listed["obj"]["mtl"], "rail.mtl")
        self.assertEqual(listed["maps"], "rail-maps.exr")
        # The OBJ: in centimetres as modelled, the file's UVs (vt's v up again), read by meshio.
        import meshio
        m = meshio.read(out / "rail.obj")
        self.assertEqual(len(m.points), 24)  # 8 corners once per face: the faces' UVs differ
        self.assertAlmostEqual(float(m.points[:, 1].max()), 30.0, places=5)
        # Each corner of each triangle has the UV the file gave that corner of its face (OBJ's v up,
        # as the file had it): the triangle's three points name the face.
        lines = (out / "rail.obj").read_text().splitlines()
        vs = [tuple(float(x) for x in l.split()[1:4]) for l in lines if l.startswith("v ")]
        vts = [tuple(float(x) for x in l.split()[1:3]) for l in lines if l.startswith("vt ")]
        want = {}
        for i, q in enumerate(quads):
            col, row = i % 3, i // 3
            for k in range(4):
                want[(i, tuple(round(c, 4) for c in pts[q[k]]))] = ((col + corner_uv[k][0]) / 3, (row + corner_uv[k][1]) / 2)
        checked = 0
        for l in lines:
            if not l.startswith("f "):
                continue
            corners = [tuple(int(x) - 1 for x in w.split("/")) for w in l.split()[1:]]
            at = [tuple(round(c, 4) for c in vs[c[0]]) for c in corners]
            face = [i for i, q in enumerate(quads) if all(p in [tuple(round(c, 4) for c in pts[j]) for j in q] for p in at)]
            self.assertEqual(len(face), 1, l)
            for (vi, ti, _), p in zip(corners, at):
                self.assertAlmostEqual(vts[ti][0], want[(face[0], p)][0], places=5)
                self.assertAlmostEqual(vts[ti][1], want[(face[0], p)][1], places=5)
                checked += 1
        self.assertEqual(checked, 36)
        self.assertEqual({round(u, 6) for u, _ in vts}, us)
        mtl = (out / "rail.mtl").read_text()
        self.assertIn("map_Kd rail.png", mtl)
        self.assertIn("map_Pr rail-roughness.png", mtl)
        self.assertEqual(png_size(out / "rail.png"), png_size(out / "rail-roughness.png"))
        exr = (out / "rail-maps.exr").read_bytes()
        self.assertEqual(exr[:4], b"\x76\x2f\x31\x01")  # OpenEXR's magic number
        for channel in (b"color.R", b"fiber.X", b"anisotropy.strength", b"vessel.V", b"ray.V", b"dive.V", b"inside.V"):
            self.assertIn(channel, exr[:4096])

        # UVs that tile (u up to 2) cannot hold wood baked per point: said, and xylo's own atlas used.
        write(mesh, tile=2.0)
        out2 = self.tmp / "out2"
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "--mesh-units", "cm", "-o", out2, "--outputs", "obj")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("its own UVs are not used: triangle", r.stdout + r.stderr)
        self.assertIn("outside [0, 1]", r.stdout + r.stderr)
        self.assertEqual(json.loads((out2 / "cutlist.json").read_text())["parts"][0]["uvs"], "xylo atlas")

    def test_a_mesh_with_a_hole_is_refused_naming_it_and_nothing_is_written(self):
        mesh = self.tmp / "shelf.obj"
        box_obj(mesh, (0, 0, 0), (300, 20, 150), drop_face=True)
        out = self.tmp / "out"
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", out)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("is not closed", r.stderr)
        self.assertIn("--repair", r.stderr)
        self.assertFalse(out.exists(), "a refusal made the output folder")
        # With --repair: closed, and the change is reported.
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", out, "--repair")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("filled 1 hole", r.stdout)
        cut = json.loads((out / "cutlist.json").read_text())
        self.assertEqual(cut["parts"][0]["repairs"][0][:13], "filled 1 hole")
        self.assertAlmostEqual(cut["parts"][0]["volume_mm3"], 300 * 20 * 150, delta=1)

    def test_each_bad_mesh_gets_its_own_message_exit_2_and_no_output(self):
        empty = self.tmp / "empty.obj"
        empty.write_text("")
        truncated = self.tmp / "cut.stl"
        truncated.write_bytes(b"\0" * 80 + struct.pack("<I", 12) + b"\0" * 100)
        nan = self.tmp / "nan.stl"
        tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, float("nan"), 1, 0, 0)
        nan.write_bytes(b"\0" * 80 + struct.pack("<I", 1) + tri)
        flat = self.tmp / "flat.obj"
        flat.write_text("v 0 0 0\nv 100 0 0\nv 100 0 100\nv 0 0 100\nf 1 2 3 4\nf 1 4 3 2\n")
        cubes = self.tmp / "cubes.obj"  # two cubes that share one corner
        with open(cubes, "w") as f:
            for off in (0, 10):
                for c in range(8):
                    f.write("v %g %g %g\n" % tuple(off + (10 if c >> k & 1 else 0) for k in range(3)))
            for base in (0, 8):
                for q in ((0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)):
                    f.write("f %d %d %d %d\n" % tuple(base + i + 1 for i in q))
        for mesh, words in ((empty, "empty file"), (truncated, "truncated binary STL: its header says 12 triangles"),
                            (nan, "not a number (NaN)"), (flat, "is flat"), (cubes, "non-manifold vertex"),
                            (self.tmp / "missing.obj", "missing.obj")):
            out = self.tmp / ("out-" + mesh.stem)
            r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", out)
            self.assertEqual(r.returncode, 2, (mesh.name, r.stderr))
            self.assertIn(words, r.stderr, mesh.name)
            self.assertFalse(out.exists(), mesh.name)

    def test_downloaded_meshes_are_cut_whole_their_sheets_dropped_and_broken_parts_skipped(self):
        # The failure classes of downloaded furniture (tienvsfu/3d-chairs), in meshes of our own:
        # a cushion with a stray triangle, a support with fins and an internal sheet, a caster
        # with a shell inside it (no repair makes that a part), a leg in metres read as mm.
        def write(path, boxes, sheets=()):
            with open(path, "w") as f:
                n = 0
                for lo, hi in boxes:
                    for c in range(8):
                        f.write("v %g %g %g\n" % tuple(hi[k] if c >> k & 1 else lo[k] for k in range(3)))
                    for q in ((0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)):
                        f.write("f %d %d %d %d\n" % tuple(n + i + 1 for i in q))
                    n += 8
                for face in sheets:  # faces on their own (the cleaning merges their shared points)
                    for v in face:
                        f.write("v %g %g %g\n" % v)
                    f.write("f " + " ".join(str(n + i + 1) for i in range(len(face))) + "\n")
                    n += len(face)
        cushion, support, caster, leg = (self.tmp / n for n in ("cushion.obj", "support.obj", "caster.obj", "leg.obj"))
        write(cushion, [((0, 0, 0), (400, 60, 400))], [((500, 0, 0), (520, 0, 0), (500, 20, 0))])
        write(support, [((0, 0, 0), (40, 300, 40))],
              [((50, y, 0), (90, y, 0), (90, y, 30), (50, y, 30)) for y in (0, 100, 200)] +
              [((10, 150, 10), (30, 150, 10), (30, 150, 30), (10, 150, 30))] +  # inside the box
              [((50, 250, 0), (90, 250, 0), (90, 250, 30)), ((90, 250, 0), (90, 280, 30), (90, 250, 30))])  # bent
        write(caster, [((0, 0, 0), (50, 50, 50)), ((10, 10, 10), (40, 40, 40))])
        write(leg, [((0.3, 0.3, 0.3), (0.34, 1.6, 0.34))])  # no voxel centre inside

        # Every file's problems in one run, each with its fix.
        out = self.tmp / "out"
        r = self.run_xylo("cut", self.log, "--mesh", cushion, "--mesh", support, "--mesh", caster, "-o", out)
        self.assertEqual(r.returncode, 2, r.stderr)
        for words in ("cushion.obj: part cushion-2 is flat", "support.obj: part support-3 is flat",
                      "is an open sheet of 2 faces", "caster.obj: part caster-2 lies inside part caster",
                      "--repair drops it"):
            self.assertIn(words, r.stderr)
        self.assertFalse(out.exists())

        # --repair drops the sheets (the shape is the same: the volumes are exact), and
        # --skip-unrepairable leaves the caster's inner shell out with its reason.
        r = self.run_xylo("cut", self.log, "--mesh", cushion, "--mesh", support, "--mesh", caster, "-o", out,
                          "--repair", "--skip-unrepairable", "--outputs", "vdb")
        self.assertEqual(r.returncode, 0, r.stderr)
        cut = json.loads((out / "cutlist.json").read_text())
        volumes = {p["name"]: p["volume_mm3"] for p in cut["parts"]}
        self.assertEqual(sorted(volumes), ["caster", "cushion", "support"])
        for name, v in (("cushion", 400 * 60 * 400), ("support", 40 * 300 * 40), ("caster", 50 ** 3)):
            self.assertAlmostEqual(volumes[name], v, delta=1e-6 * v, msg=name)  # dropping moves nothing
        cleaning = "\n".join(cut["cleaning"])
        self.assertIn("cushion.obj: dropped 1 piece enclosing no volume", cleaning)
        self.assertIn("support.obj: dropped 5 pieces enclosing no volume", cleaning)
        self.assertRegex(cleaning, r"2 faces each, 10 in all\), around \([-\d., ]+\) mm, \([-\d., ]+\) mm, "
                                   r"\([-\d., ]+\) mm and 2 more", "where the pieces were")
        self.assertEqual([(s["name"], Path(s["source"]).name) for s in cut["skipped"]], [("caster-2", "caster.obj")])
        self.assertIn("lies inside part caster", cut["skipped"][0]["reasons"][0])
        self.assertIn("skipped part caster-2", r.stdout + r.stderr)

        # --part cuts the part it names whatever the file's other parts are.
        r = self.run_xylo("cut", self.log, "--mesh", caster, "--part", "caster", "-o", self.tmp / "one",
                          "--outputs", "vdb")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual([p["name"] for p in json.loads((self.tmp / "one" / "cutlist.json").read_text())["parts"]],
                         ["caster"])
        r = self.run_xylo("cut", self.log, "--mesh", caster, "--part", "caster-2", "-o", self.tmp / "two")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("lies inside part caster", r.stderr)

        # A file in metres read as mm: the refusal says which units would make it a leg.
        r = self.run_xylo("cut", self.log, "--mesh", leg, "-o", self.tmp / "leg")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("no voxel centre lies inside it", r.stderr)
        self.assertIn("with --mesh-units m it would be 1300 mm", r.stderr)

    def test_a_log_too_small_says_the_setting_that_fits_and_a_cap_that_changes_nothing_is_warned_of(self):
        table = self.tmp / "table.obj"
        box_obj(table, (0, 0, 0), (600, 700, 40))  # wider than the log's 252 mm radius allows
        r = self.run_xylo("cut", self.log, "--mesh", table, "-o", self.tmp / "a", "--outputs", "vdb")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("does not fit in the log", r.stderr)
        self.assertIn("log.radius_mm only caps it", r.stderr)
        m = re.search(r"rings\.years = (\d+) would fit it", r.stderr)
        self.assertTrue(m, r.stderr)
        # A cap above the rings' radius changes nothing, and says so.
        r = self.run_xylo("cut", self.log, "--mesh", table, "-o", self.tmp / "b", "--set", "log.radius_mm=600")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("log.radius_mm = 600 changes nothing", r.stdout + r.stderr)
        # The setting the refusal gave fits the part.
        r = self.run_xylo("cut", self.log, "--mesh", table, "-o", self.tmp / "c", "--outputs", "vdb", "--voxel", "8",
                          "--set", f"rings.years={m.group(1)}")
        self.assertEqual(r.returncode, 0, r.stderr)
        # --grow-log grows it to that setting itself, says so, and records the log it cut from.
        r = self.run_xylo("cut", self.log, "--mesh", table, "-o", self.tmp / "d", "--outputs", "vdb", "--voxel", "8",
                          "--grow-log")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(f"grew the log to hold the parts: rings.years 70 -> {m.group(1)}", r.stdout)
        listed = json.loads((self.tmp / "d" / "cutlist.json").read_text())
        self.assertEqual(listed["log"]["rings_years"], int(m.group(1)))
        self.assertIn("rings.years 70 -> ", listed["log"]["grown"])
        grid = openvdb.readAll(str(self.tmp / "d" / "table.vdb"))[1]
        self.assertIn(f"years = {m.group(1)}\n", grid["xylo:config"])

    def test_a_part_sized_for_a_chair_by_default_half_grids_a_texture_under_the_cap(self):
        # The default config's grids (bake.grids unset): a cut part's are a bake's without age and
        # reflectance, saved as half floats; bake.half = false keeps them 32-bit.
        default_log = self.tmp / "plain.toml"
        default_log.write_text(LOG.replace("[bake]\n", "[bake]\n").replace("voxel_mm = 2", "voxel_mm = 4"))
        rail = self.tmp / "rail.obj"
        box_obj(rail, (0, 0, 0), (60, 300, 30))
        r = self.run_xylo("cut", default_log, "--mesh", rail, "-o", self.tmp / "a", "--outputs", "vdb,exr",
                          "--max-texture-px", "256")
        self.assertEqual(r.returncode, 0, r.stderr)
        grids = openvdb.readAllGridMetadata(str(self.tmp / "a" / "rail.vdb"))
        names = sorted(g.name for g in grids)
        self.assertNotIn("age", names)
        self.assertNotIn("reflectance", names)
        self.assertIn("color", names)
        self.assertTrue(all(g.saveFloatAsHalf for g in grids if g.name != "surface"), names)
        # The texture would be over the cap at 4 texels per mm: made at the finest that fits, said.
        m = re.search(r"its texture would be over the cap of 256 texels at --texels-per-mm 4: made at ([0-9.]+)",
                      r.stderr)
        self.assertTrue(m, r.stderr)
        self.assertLess(float(m.group(1)), 4)
        listed = json.loads((self.tmp / "a" / "cutlist.json").read_text())
        self.assertTrue(any("over the cap of 256" in w for w in listed["warnings"]), listed["warnings"])
        # Asked for a resolution, it is refused, with the one that fits.
        r = self.run_xylo("cut", default_log, "--mesh", rail, "-o", self.tmp / "b", "--outputs", "exr",
                          "--max-texture-px", "256", "--texels-per-mm", "4")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(f"--texels-per-mm {m.group(1)} would fit", r.stderr)
        self.assertFalse((self.tmp / "b").exists())
        # 32-bit when asked.
        r = self.run_xylo("cut", default_log, "--mesh", rail, "-o", self.tmp / "c", "--outputs", "vdb",
                          "--set", "bake.half=false")
        self.assertEqual(r.returncode, 0, r.stderr)
        grids = openvdb.readAllGridMetadata(str(self.tmp / "c" / "rail.vdb"))
        self.assertFalse(any(g.saveFloatAsHalf for g in grids))

    def test_a_log_too_short_or_too_crowded_says_the_length_that_fits_and_grows_to_it(self):
        # A 1200 mm rail in the 1000 mm log: the refusal names log.length_mm and a length that holds it.
        rail = self.tmp / "rail.obj"
        box_obj(rail, (0, 0, 0), (40, 1200, 40))
        r = self.run_xylo("cut", self.log, "--mesh", rail, "-o", self.tmp / "a", "--outputs", "vdb")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("mm long, the log 1000 mm (log.length_mm, with 2 mm kept at each end): 204 mm short; "
                      "log.length_mm = 1204 would hold it", r.stderr)
        self.assertFalse((self.tmp / "a").exists())
        # Six 800 mm planks, 200 × 80 mm: four fit around the log's girth, the rest are crowded out
        # (each alone fits): refused naming a length.
        planks = []
        for k in range(6):
            planks.append(self.tmp / f"plank{k}.obj")
            box_obj(planks[-1], (0, 0, 0), (200, 800, 80))
        meshes = [a for p in planks for a in ("--mesh", p)]
        r = self.run_xylo("cut", self.log, *meshes, "-o", self.tmp / "b", "--outputs", "vdb", "--voxel", "8")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("does not fit in the log beside the parts placed before it", r.stderr)
        self.assertRegex(r.stderr, r"a longer log \(log\.length_mm = \d+, say; or --grow-log\)")
        # Grown: packed from the bottom end, the log just long enough for a second tier above the
        # first (800 + 3 mm kerf + 800, 2 mm at each end; up to 10 mm more for the scan's steps of
        # heights and 10 for the whole centimetres the log grows by), no more rings
        # (every plank fits the girth alone); all cut.
        r = self.run_xylo("cut", self.log, *meshes, "-o", self.tmp / "c", "--outputs", "vdb", "--voxel", "8",
                          "--grow-log")
        self.assertEqual(r.returncode, 0, r.stderr)
        listed = json.loads((self.tmp / "c" / "cutlist.json").read_text())
        self.assertEqual(len(listed["parts"]), 6)
        self.assertGreaterEqual(listed["log"]["length_mm"], 800 + 3 + 800 + 4)
        self.assertLessEqual(listed["log"]["length_mm"], 800 + 3 + 800 + 4 + 20)
        self.assertEqual(listed["log"]["rings_years"], 70)
        self.assertIn("log.length_mm 1000 -> ", r.stdout)
        heights = sorted(p["height_mm"] for p in listed["parts"])
        self.assertGreaterEqual(heights[-1] - heights[0], 803, "the parts were not stacked along the grown log")

    def test_output_folders_as_people_name_them(self):
        mesh = self.tmp / "rail.obj"
        box_obj(mesh, (0, 0, 0), (30, 400, 30))
        # A trailing slash, a folder made whole, and the layout inside the folder the run makes.
        for out in (str(self.tmp / "a") + "/", self.tmp / "b" / "c" / "d"):
            r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", out, "--layout", Path(out) / "layout.svg")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue((Path(out) / "rail.vdb").is_file())
            self.assertIn("<svg", (Path(out) / "layout.svg").read_text())
            self.assertEqual([p.name for p in Path(out).iterdir() if p.name.startswith(".")], [], "staging left behind")

    def test_a_failure_after_the_folder_was_made_removes_it(self):
        veneer = self.tmp / "veneer.obj"
        box_obj(veneer, (0.3, 0.1, 0.3), (300.3, 400.1, 0.9))  # 0.6 mm thin: no 2 mm voxel centre inside
        out = self.tmp / "out"
        r = self.run_xylo("cut", self.log, "--mesh", veneer, "-o", out)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("part veneer: no voxel centre lies inside it at 2 mm voxels", r.stderr)
        self.assertFalse(out.exists())
        # Beside a leg, with --skip-unrepairable: the leg is cut, the veneer skipped with that reason.
        leg = self.tmp / "leg.obj"
        box_obj(leg, (0, 0, 0), (30, 300, 30))
        r = self.run_xylo("cut", self.log, "--mesh", leg, "--mesh", veneer, "-o", out, "--skip-unrepairable")
        self.assertEqual(r.returncode, 0, r.stderr)
        listed = json.loads((out / "cutlist.json").read_text())
        self.assertEqual([p["name"] for p in listed["parts"]], ["leg"])
        self.assertEqual([s["name"] for s in listed["skipped"]], ["veneer"])
        self.assertIn("no voxel centre lies inside it", listed["skipped"][0]["reasons"][0])
        self.assertFalse((out / "veneer.vdb").exists())
        self.assertTrue((out / "leg.vdb").is_file())

    def test_parts_that_would_share_a_file_are_refused(self):
        for name in ("leg 1.obj", "leg_1.obj"):
            box_obj(self.tmp / name, (0, 0, 0), (30, 300, 30))
        r = self.run_xylo("cut", self.log, "--mesh", self.tmp / "leg 1.obj", "--mesh", self.tmp / "leg_1.obj",
                          "-o", self.tmp / "out")
        self.assertEqual(r.returncode, 2)
        self.assertIn("would both be written to leg_1.vdb", r.stderr)
        # A part's colour texture named as another's roughness map: refused before any work.
        for name in ("leg.obj", "leg-roughness.obj"):
            box_obj(self.tmp / name, (0, 0, 0), (30, 300, 30))
        r = self.run_xylo("cut", self.log, "--mesh", self.tmp / "leg.obj", "--mesh", self.tmp / "leg-roughness.obj",
                          "-o", self.tmp / "out2", "--outputs", "obj")
        self.assertEqual(r.returncode, 2)
        self.assertIn("parts leg and leg-roughness would both be written to leg-roughness.png", r.stderr)
        self.assertFalse((self.tmp / "out2").exists())
        # The same part asked for twice is cut once.
        r = self.run_xylo("cut", self.log, "--mesh", self.tmp / "leg_1.obj", "--part", "leg_1", "--part", "leg_1",
                          "-o", self.tmp / "out")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len(json.loads((self.tmp / "out" / "cutlist.json").read_text())["parts"]), 1)

    def test_double_sided_faces_are_cleaned_and_said(self):
        mesh = self.tmp / "rail.obj"
        box_obj(mesh, (0, 0, 0), (30, 400, 30), double_sided=True)
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", self.tmp / "out")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("reversed twins of double-sided faces", r.stdout)

    def test_a_failure_leaves_an_earlier_set_as_it_was(self):
        mesh = self.tmp / "rail.obj"
        box_obj(mesh, (0, 0, 0), (30, 400, 30))
        out = self.tmp / "out"
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        before = {p.name: p.read_bytes() for p in out.iterdir()}
        too_long = self.tmp / "pole.obj"
        box_obj(too_long, (0, 0, 0), (30, 1200, 30))
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "--mesh", too_long, "-o", out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("part pole does not fit in the log: it is 1200 mm long", r.stderr)
        after = {p.name: p.read_bytes() for p in out.iterdir()}
        self.assertEqual(before, after)

    def test_a_placement_that_leaves_the_log_is_refused_with_the_distance(self):
        mesh = self.tmp / "rail.obj"
        box_obj(mesh, (0, 0, 0), (30, 400, 30))
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", self.tmp / "out", "--place", "0,900,0,0,0,0")
        self.assertEqual(r.returncode, 2)
        self.assertIn("part rail leaves the log", r.stderr)
        self.assertIn("100 mm above the log's top end", r.stderr)

    def test_up_z_turns_the_part_grids_as_blender_turns_the_glb(self):
        mesh = self.tmp / "rail.obj"
        box_obj(mesh, (0, 0, 0), (30, 400, 30))
        out = self.tmp / "out"
        r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", out, "--up", "z", "--outputs", "vdb",
                          "--grids", "density,fiber")
        self.assertEqual(r.returncode, 0, r.stderr)
        vdb = str(out / "rail.vdb")
        self.assertEqual(openvdb.readMetadata(vdb)["xylo:up"], "z")
        self.assertEqual(json.loads((out / "cutlist.json").read_text())["up"], "z")
        # The rail's length (y, 400 mm) is the world's z; its index y maps to world z.
        density = openvdb.read(vdb, "density")
        lo, hi = density.evalActiveVoxelBoundingBox()
        a, b = density.transform.indexToWorld(lo), density.transform.indexToWorld(hi)
        extent = [abs(b[k] - a[k]) for k in range(3)]
        self.assertGreater(extent[2], 0.39)  # metres
        self.assertLess(extent[1], 0.031)
        # Its fibre runs along the rail: world z.
        f = openvdb.read(vdb, "fiber").getConstAccessor().getValue(tuple((l + h) // 2 for l, h in zip(lo, hi)))
        self.assertGreater(abs(f[2]), 0.99)

    def test_bad_options_are_named(self):
        mesh = self.tmp / "rail.obj"
        box_obj(mesh, (0, 0, 0), (30, 400, 30))
        for args, words in ((["--sawing", "diagonal"], "--sawing: expected flat, quarter or rift"),
                            (["--mesh-units", "ft"], "--mesh-units"),
                            (["--part", "rial"], "did you mean rail?"),
                            (["--layout", str(self.tmp / "l.jpg")], "expected a .png or .svg"),
                            (["--seed", "-5"], "expected a whole number >= 0, got -5"),
                            (["--threads", "-1"], "expected a whole number >= 0, got -1"),
                            (["--up", "x"], '--up: expected y')):
            r = self.run_xylo("cut", self.log, "--mesh", mesh, "-o", self.tmp / "out", *args)
            self.assertEqual(r.returncode, 2, args)
            self.assertIn(words, r.stderr)


if __name__ == "__main__":
    unittest.main()
