"""Scale-out from the command line (issue 18), through the built binary in $XYLO_BIN: `xylo plan`,
`xylo bake --manifest M --shard K` and `--shard K/N`, `xylo merge`, and `info`, `verify` and
`slice` of a manifest; the refusals; and the plan of a 10^11-voxel log.

Run with Debian's interpreter:
  XYLO_BIN=$PWD/build/tools/xylo PYTHONPATH=tests/cli /usr/bin/python3 -m unittest -v test_shard_cli
"""

import json
import os
import re
import subprocess
import tempfile
import unittest
from pathlib import Path

from cli_util import run_xylo, xylo_binary

XYLO = None


def setUpModule():
    global XYLO
    XYLO = xylo_binary()


def png_pixels(path):
    """The decoded pixels of a PNG (Debian's python3-pil)."""
    from PIL import Image
    with Image.open(path) as im:
        return im.convert("RGB").tobytes(), im.size


class Shards(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="xylo-shards-")
        self.dir = Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def run_xylo(self, *args, ok=True):
        return run_xylo(*args, cwd=self.dir, check=ok)

    def refused(self, *args, says):
        before = sorted(p.name for p in self.dir.rglob("*"))
        r = self.run_xylo(*args, ok=False)
        self.assertEqual(r.returncode, 2, f"xylo {' '.join(args)}:\n{r.stdout}\n{r.stderr}")
        self.assertIn(says, r.stderr)
        self.assertEqual(sorted(p.name for p in self.dir.rglob("*")), before, "a refusal changed the folder")
        return r

    def content_hash(self, path):
        r = self.run_xylo("verify", path)
        m = re.search(r"verified \(\d+ grids, content hash ([0-9a-f]{32})\)", r.stdout)
        self.assertIsNotNone(m, r.stdout)
        return m.group(1)

    def test_plan_bake_merge_and_the_manifest_as_a_source(self):
        r = self.run_xylo("plan", "--voxel", "3", "--shards", "3", "--no-calibrate", "-o", "plan.json")
        self.assertIn("3 slabs along the tree's axis", r.stdout)
        self.assertIn("an estimate", r.stdout)
        manifest = json.loads((self.dir / "plan.json").read_text())
        self.assertEqual(manifest["format"], "xylo-shard-manifest")
        files = [self.dir / s["file"] for s in manifest["shards"]]
        self.assertEqual([f.parent.name for f in files], ["plan-shards"] * 3)
        # Before any shard: info says none is there, verify fails, merge refuses and writes nothing.
        self.assertIn("0 of 3 shards present", self.run_xylo("info", "plan.json").stdout)
        v = self.run_xylo("verify", "plan.json", ok=False)
        self.assertEqual(v.returncode, 2)
        self.assertIn("shard 1 (", v.stdout)
        self.assertIn("missing", v.stdout)
        self.refused("merge", "plan.json", "-o", "merged.vdb", says="3 of 3 shards are not complete")

        for k in range(3):
            out = self.run_xylo("bake", "--manifest", "plan.json", "--shard", str(k)).stdout
            self.assertIn(f"(shard {k}/3 of plan {manifest['plan']})", out)
        stamps = [f.stat().st_mtime_ns for f in files]
        # Again: complete and verified, so skipped, and the files untouched.
        for k in range(3):
            self.assertIn("skipped", self.run_xylo("bake", "--manifest", "plan.json", "--shard", str(k)).stdout)
        self.assertEqual([f.stat().st_mtime_ns for f in files], stamps)
        self.assertIn("3 of 3 shards complete", self.run_xylo("verify", "plan.json").stdout)
        self.assertIn("3 of 3 shards present", self.run_xylo("info", "plan.json").stdout)

        self.run_xylo("merge", "plan.json", "-o", "merged.vdb")
        self.run_xylo("bake", "--voxel", "3", "-o", "single.vdb")
        self.assertEqual(self.content_hash("merged.vdb"), self.content_hash("single.vdb"))

        # A slice of the manifest is the merged file's, and reads only the shards it touches: an end
        # face low in the log needs the first shard alone, so the others may be gone.
        self.run_xylo("slice", "merged.vdb", "--preset", "end", "--height", "12", "--px", "96", "--png", "a.png")
        files[1].rename(self.dir / "away1.vdb")
        files[2].rename(self.dir / "away2.vdb")
        r = self.run_xylo("slice", "plan.json", "--preset", "end", "--height", "12", "--px", "96", "--png", "b.png")
        self.assertIn("(shard 0 of 3)", r.stdout)
        self.assertEqual(png_pixels(self.dir / "a.png"), png_pixels(self.dir / "b.png"))
        # A face along the log needs all three, and says which is missing.
        self.refused("slice", "plan.json", "--preset", "radial", "--png", "c.png", says="shard 1 (")
        # xylo sample reads a manifest as slice does: the shards near its points alone, the values
        # those of the merged file (the same grids, trilinear at the same points: equal exactly).
        at = ["--at", "20,10,5", "--at", "-30,14,40"]
        merged = json.loads(self.run_xylo("sample", "merged.vdb", *at).stdout)
        sharded = json.loads(self.run_xylo("sample", "plan.json", *at).stdout)
        self.assertEqual(sharded, merged)
        self.assertTrue(all(p["inside"] for p in merged))
        self.refused("sample", "plan.json", "--at", "0,150,0", says="the points need shards that are not complete:\n  shard 2 (")
        self.refused("sample", "plan.json", "--set", "seed=2", "--at", "0,10,0", says="a manifest's shards are baked")

    def test_a_shard_of_a_config_and_the_refusals(self):
        r = self.run_xylo("bake", "--voxel", "3", "--shard", "1/3", "-o", "one.vdb")
        self.assertIn("(shard 1/3 of plan", r.stdout)
        info = self.run_xylo("info", "one.vdb").stdout
        self.assertIn("xylo:shard", info)
        self.refused("bake", "--voxel", "3", "--shard", "3/3", "-o", "x.vdb", says="--shard: expected K/N")
        self.refused("bake", "--voxel", "3", "--shard", "2", "-o", "x.vdb", says="--shard: expected K/N")
        self.refused("bake", "--voxel", "3", "--shard", "1/1000", "-o", "x.vdb", says="at most that many slabs")

        self.run_xylo("plan", "--voxel", "4", "--shards", "2", "--no-calibrate", "-o", "plan.json")
        self.refused("bake", "--manifest", "plan.json", "--shard", "1", "--voxel", "2", says="the manifest fixes the config")
        self.refused("bake", "--manifest", "plan.json", "--shard", "2", says="has shards 0 … 1")
        self.refused("bake", "--manifest", "plan.json", says="expected --shard K")
        self.refused("plan", "--voxel", "4", "--max-memory", "0.00001", "--no-calibrate", says="--max-memory")
        self.refused("plan", "--voxel", "4", "--slurm", "jobs", says="expected -o MANIFEST.json")
        self.refused("plan", "--voxel", "4", "-o", "plan.txt", says="a name ending in .json")
        # An edited manifest: a shard's box moved by a leaf.
        m = json.loads((self.dir / "plan.json").read_text())
        m["shards"][0]["index_box"][4] += 8
        m["shards"][1]["index_box"][1] += 8
        (self.dir / "edited.json").write_text(json.dumps(m))
        self.refused("bake", "--manifest", "edited.json", "--shard", "0", says="manifest key plan")
        (self.dir / "broken.json").write_text("{\"format\": \"xylo-shard-manifest\", \"version\": 1}")
        self.refused("merge", "broken.json", "-o", "m.vdb", says="manifest key config: missing")

    def test_the_disk_each_shard_takes_is_what_the_plan_said(self):
        # The plan encodes its calibration bake (64³ voxels) and takes each grid's bytes per voxel
        # from the file it wrote: each shard's .vdb within 6 % of the plan's figure (measured:
        # within 2-3 %; the block is one place of the log, a shard its whole height). The figure
        # the memory gave before (half the grids' memory) was 9-12 % low here, 15-22 % at 0.5 mm.
        self.run_xylo("plan", "--voxel", "1", "--shards", "3", "-o", "plan.json")
        m = json.loads((self.dir / "plan.json").read_text())
        per_voxel = m["calibration"]["bytes_per_voxel"]
        self.assertEqual(set(per_voxel), set(m["grids"]))
        for k in range(len(m["shards"])):
            self.run_xylo("bake", "--manifest", "plan.json", "--shard", str(k), "-q")
        for s in m["shards"]:
            size = (self.dir / s["file"]).stat().st_size
            self.assertLess(abs(size - s["disk_bytes"]) / size, 0.06, f"shard {s['index']}: {size} bytes, planned {s['disk_bytes']:.0f}")
        plan = self.run_xylo("info", "plan.json").stdout
        self.assertIn("bytes per voxel (density ", plan)

    def test_the_plan_of_a_log_of_ten_to_the_eleven_voxels(self):
        # 300 mm across (60 rings of 2.4 mm), 2 m long, at 0.1 mm: what the README states.
        r = self.run_xylo("plan", "--set", "log.length_mm=2000", "--set", "rings.years=60", "--voxel", "0.1",
                          "--units", "mm", "--max-memory", "16", "--no-calibrate", "--json")
        m = json.loads(r.stdout)
        self.assertGreater(m["total"]["active_voxels"], 1e11)
        self.assertLessEqual(m["total"]["largest_shard_memory_bytes"], 16e9)
        self.assertEqual(sum(s["active_voxels"] for s in m["shards"]), m["total"]["active_voxels"])
        self.assertGreater(len(m["shards"]), m["total"]["single_bake_memory_bytes"] / 16e9)
        print(f"\n10^11 log: {m['total']['active_voxels']:.3g} voxels, {len(m['shards'])} shards, "
              f"largest {m['total']['largest_shard_memory_bytes'] / 1e9:.1f} GB, disk {m['total']['disk_bytes'] / 1e12:.2f} TB, "
              f"{m['total']['core_hours']:.1f} core-hours (estimate)")


if __name__ == "__main__":
    unittest.main()
