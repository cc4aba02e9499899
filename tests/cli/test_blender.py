"""A bake rendered by Blender with tools/blender/xylo_render.py: solid wood, not a fog.

A 40 x 20 x 40 mm block of configs/default.toml (0.25 mm voxels, grids in metres) is rendered
looking straight down onto its end face (the script stands the log upright), with a transparent
background so that the alpha is the volume's coverage. The camera's placement (the script's
--camera-json) says where the block's end face must appear: a square whose side is its 40.25 mm
(the voxels' extent) over its distance, times the lens over the sensor. Checked: the wood is
opaque there (alpha >= 0.95 over >= 95 % of that square), its colour is the colour grid's (the
hue of the mean rendered colour within 25° of the mean albedo's: the light is near white, the
sRGB view transform keeps hue close), and the rings show: the face's luminance profile out from
the pith follows the bake's albedo profile (correlation >= 0.6). Skipped where
Blender is not installed; scripts/deps.sh installs it.
"""
import colorsys
import json
import os
import shutil
import statistics
import subprocess
import tempfile
import unittest
from pathlib import Path

from cli_util import xylo_binary

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "tools" / "blender" / "xylo_render.py"
REGION = "-20,100,-20,20,120,20"  # x0,y0,z0,x1,y1,z1 mm: the end face on top is 40 x 40 mm at y = 120


@unittest.skipUnless(shutil.which("blender"), "blender not installed (Debian's blender; scripts/deps.sh installs it)")
class BlenderRender(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = Path(tempfile.mkdtemp(prefix="xylo_blender_"))
        cls.vdb = cls.tmp / "block.vdb"
        cls.vdb_z = cls.tmp / "block-z.vdb"
        for path, up in ((cls.vdb, "y"), (cls.vdb_z, "z")):
            subprocess.run([xylo_binary(), "bake", str(ROOT / "configs" / "default.toml"), "--region", REGION,
                            "--voxel", "0.25", "--grids", "density,color", "--up", up, "-o", str(path), "-q"],
                           check=True)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def render(self, look, name, vdb=None):
        png, cam = self.tmp / (name + ".png"), self.tmp / (name + ".json")
        r = subprocess.run(["blender", "-b", "--python", str(SCRIPT), "--", str(vdb or self.vdb), str(png), "--look", look,
                            "--view", "end", "--samples", "16", "--size", "200,200", "--transparent",
                            "--camera-json", str(cam)], capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout[-2000:] + r.stderr[-2000:])
        from PIL import Image
        return Image.open(png).convert("RGBA"), json.loads(cam.read_text())

    def face_square(self, cam):
        """The pixel box where the block's end face appears (centred: the camera looks at its box's centre)."""
        w, h = cam["size"]
        top = 0.120 + 0.000125  # the last voxels' upper faces, metres (Blender's z is the log's y)
        distance = cam["location"][2] - top
        side_px = 0.04025 / distance * cam["lens_mm"] / cam["sensor_mm"] * w
        cx = w / 2 + (0.0 - cam["location"][0]) / distance * cam["lens_mm"] / cam["sensor_mm"] * w
        cy = h / 2 - (0.0 - cam["location"][1]) / distance * cam["lens_mm"] / cam["sensor_mm"] * w
        return cx, cy, side_px

    def test_a_bake_renders_as_solid_wood_with_its_colour_and_rings(self):
        self.check_solid_wood(self.vdb, "solid")

    def test_a_z_up_bake_shows_its_end_face_on_top_too(self):
        # xylo bake --up z stands the log upright in the file: the script leaves it so.
        self.check_solid_wood(self.vdb_z, "solid-z")

    def check_solid_wood(self, vdb, name):
        img, cam = self.render("solid", name, vdb)
        self.assertGreater(cam["density_scale"], 1e4)  # the rule for 0.25 mm voxels in metres
        cx, cy, side = self.face_square(cam)
        inner = [(x, y) for y in range(img.height) for x in range(img.width)
                 if abs(x + 0.5 - cx) < side / 2 - 1 and abs(y + 0.5 - cy) < side / 2 - 1]
        self.assertGreater(len(inner), 0.1 * img.width * img.height)
        px = img.load()
        opaque = sum(1 for p in inner if px[p][3] >= 242)
        self.assertGreaterEqual(opaque / len(inner), 0.95, "the end face is not opaque: a fog, not wood")
        # Outside the face's square (two pixels off), nothing: the block is framed where expected.
        corners = [(0, 0), (img.width - 1, 0), (0, img.height - 1), (img.width - 1, img.height - 1)]
        self.assertTrue(all(px[c][3] == 0 for c in corners))

        # The colour: the mean rendered colour's hue against the colour grid's mean albedo's.
        import numpy as np
        import pyopenvdb as openvdb
        colour = openvdb.read(str(self.vdb), "color")  # the Y-up bake's: the same colours, index by index
        albedo = np.mean([item["value"] for item in colour.citerOnValues()], axis=0)
        rgb = np.mean([px[p][:3] for p in inner], axis=0) / 255.0
        hue_albedo = colorsys.rgb_to_hsv(*albedo)[0] * 360
        hue_render = colorsys.rgb_to_hsv(*rgb)[0] * 360
        self.assertLess(abs(hue_render - hue_albedo), 25, (albedo, rgb))

        # The rings: the luminance's profile out from the pith (the face's centre), averaged around
        # each radius of one pixel (which averages the render's noise away), follows the albedo's
        # profile over the same radii of the bake's top layer of voxels: the rings rendered are
        # the bake's (Pearson correlation >= 0.6), with a contrast of at least a level.
        def luminance(c):
            return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
        rendered, albedo_rings = {}, {}
        for q in inner:
            r = int(((q[0] + 0.5 - cx) ** 2 + (q[1] + 0.5 - cy) ** 2) ** 0.5)
            rendered.setdefault(r, []).append(luminance(px[q]))
        top = max(item["min"][1] for item in colour.citerOnValues() if item["depth"] == 3)
        px_per_voxel = side / (0.04025 / 0.00025)
        for item in colour.citerOnValues():
            if item["depth"] != 3 or item["min"][1] != top:
                continue
            i, k = item["min"][0], item["min"][2]
            r = int(((i * i + k * k) ** 0.5) * px_per_voxel)
            albedo_rings.setdefault(r, []).append(luminance(item["value"]))
        radii = [r for r, v in rendered.items() if len(v) >= 30 and len(albedo_rings.get(r, [])) >= 10]
        self.assertGreater(len(radii), 30)
        a = [statistics.mean(rendered[r]) for r in radii]
        b = [statistics.mean(albedo_rings[r]) for r in radii]
        self.assertGreater(statistics.pstdev(a), 1.0, "no ring contrast on the end face")  # 8-bit levels
        self.assertGreater(statistics.correlation(a, b), 0.6, "the end face's rings are not the bake's")

    def test_parts_cut_apart_render_together_where_their_mesh_has_them(self):
        # Two 20 x 30 x 20 mm boxes 20 mm apart in one mesh: xylo cut makes two parts, each .vdb
        # in the mesh's frame; rendered together from above, each is opaque where the mesh has it
        # (the script turns both as Blender turns a Y-up file: mesh (x, y, z) -> (x, -z, y)) and
        # the gap between them is empty.
        mesh = self.tmp / "pair.obj"
        with open(mesh, "w") as f:
            for x0 in (0, 40):
                for c in range(8):
                    f.write("v %g %g %g\n" % (x0 + (20 if c & 1 else 0), 30 if c & 2 else 0, 20 if c & 4 else 0))
            for base in (0, 8):
                for q in ((0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)):
                    f.write("f %d %d %d %d\n" % tuple(base + i + 1 for i in q))
        out = self.tmp / "pair"
        subprocess.run([xylo_binary(), "cut", str(ROOT / "configs" / "default.toml"), "--mesh", str(mesh), "-o", str(out),
                        "--outputs", "vdb", "--grids", "density,color", "--voxel", "0.5", "-q"], check=True)
        parts = sorted(out.glob("*.vdb"))
        self.assertEqual(len(parts), 2)
        png, cam_json = self.tmp / "pair.png", self.tmp / "pair.json"
        r = subprocess.run(["blender", "-b", "--python", str(SCRIPT), "--", *map(str, parts), str(png), "--view", "end",
                            "--samples", "8", "--size", "240,120", "--transparent", "--camera-json", str(cam_json)],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout[-2000:] + r.stderr[-2000:])
        from PIL import Image
        img, cam = Image.open(png).convert("RGBA"), json.loads(cam_json.read_text())
        # Both boxes framed: 60 mm across, and at most a leaf node (8 voxels, 4 mm) more each side
        # (Blender's box of a volume is its leaf nodes').
        self.assertGreater(cam["box_hi"][0] - cam["box_lo"][0], 0.060)
        self.assertLess(cam["box_hi"][0] - cam["box_lo"][0], 0.068 + 0.001)
        w, h = cam["size"]
        distance = cam["location"][2] - 0.030
        scale = cam["lens_mm"] / cam["sensor_mm"] * w / distance  # pixels per metre on the top faces
        px = img.load()

        def pixels(x0, x1, y0, y1, margin):  # Blender x, y in metres, `margin` pixels in from the edges
            return [(i, j) for j in range(h) for i in range(w)
                    if x0 * scale + margin < i + 0.5 - w / 2 + cam["location"][0] * scale < x1 * scale - margin
                    and y0 * scale + margin < h / 2 - j - 0.5 + cam["location"][1] * scale < y1 * scale - margin]
        for x0 in (0.0, 0.040):
            top = pixels(x0, x0 + 0.020, -0.020, 0.0, 2)  # the box's top: mesh z 0..20 mm is Blender y -0.02..0
            self.assertGreater(len(top), 400)
            opaque = sum(1 for p in top if px[p][3] >= 242)
            self.assertGreaterEqual(opaque / len(top), 0.95, "box at x = %g m" % x0)
        # The gap, 4 pixels in from the boxes' top edges: the sides facing the camera reach 1.7 px
        # into it (30 mm walls seen from 224 mm above the tops, 10 mm off the axis), and a volume's
        # edge is soft over about a pixel.
        gap = pixels(0.020, 0.040, -0.020, 0.0, 4)
        self.assertGreater(len(gap), 300)
        self.assertTrue(all(px[p][3] == 0 for p in gap), "wood between the boxes")

    def test_a_parts_volume_renders_the_colour_of_its_surface(self):
        # A 40 x 30 x 40 mm block cut to its .vdb and its .glb, each rendered by the script in the
        # same light, looking down onto its top: the middle of the face has the same colour in
        # both — relative luminance within 25 % (the volume's multiple scattering against the
        # surface's diffuse and specular lobes; before the albedo was inverted the volume came out
        # at 40 %) and hue within 10°. The .glb's base colour is the field's colour at the surface,
        # the volume's albedo the one whose thick volume reflects that colour.
        mesh = self.tmp / "block.obj"
        with open(mesh, "w") as f:
            for c in range(8):
                f.write("v %g %g %g\n" % (40 if c & 1 else 0, 30 if c & 2 else 0, 40 if c & 4 else 0))
            for q in ((0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)):
                f.write("f %d %d %d %d\n" % tuple(i + 1 for i in q))
        out = self.tmp / "block"
        subprocess.run([xylo_binary(), "cut", str(ROOT / "configs" / "default.toml"), "--mesh", str(mesh), "-o", str(out),
                        "--outputs", "vdb,glb", "--grids", "density,color", "--voxel", "0.5", "-q"], check=True)
        from PIL import Image
        means = {}
        for part in ("block.vdb", "block.glb"):
            png = self.tmp / (part + ".png")
            r = subprocess.run(["blender", "-b", "--python", str(SCRIPT), "--", str(out / part), str(png), "--view", "end",
                                "--samples", "16", "--size", "200,200"], capture_output=True, text=True, timeout=300)
            self.assertEqual(r.returncode, 0, r.stdout[-2000:] + r.stderr[-2000:])
            img = Image.open(png).convert("RGB")
            px = [img.getpixel((i, j)) for i in range(80, 120) for j in range(80, 120)]  # inside the face
            means[part] = [sum(p[k] for p in px) / len(px) / 255 for k in range(3)]

        def luminance(srgb):
            lin = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in srgb]
            return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]
        ratio = luminance(means["block.vdb"]) / luminance(means["block.glb"])
        hues = [colorsys.rgb_to_hsv(*means[p])[0] * 360 for p in ("block.vdb", "block.glb")]
        print("[ volume vs surface ] luminance ratio %.3f, hues %.1f° and %.1f°" % (ratio, *hues))
        self.assertGreater(ratio, 0.75, means)
        self.assertLess(ratio, 1.25, means)
        self.assertLess(abs(hues[0] - hues[1]), 10, means)

    def test_bad_input_is_refused_with_a_message(self):
        r = subprocess.run(["blender", "-b", "--python", str(SCRIPT), "--", str(self.tmp / "missing.vdb"),
                            str(self.tmp / "x.png")], capture_output=True, text=True, timeout=120)
        self.assertIn("xylo_render: error: ", r.stderr)
        self.assertIn("missing.vdb: no such file", r.stderr)


if __name__ == "__main__":
    unittest.main()
