"""The paper's figures, re-rendered by scripts/figures.py's commands and compared with docs/figures/."""
# A mismatch keeps the new picture and a difference image in a folder it names, to be looked at.
# Tolerance: the pictures are deterministic on one machine; across CPUs libm's last bits may
# flip a vessel edge or a cell boundary, so up to 0.2 % of pixels may differ by more than 8
# levels, and the mean difference must stay under 0.5 levels.

import importlib.util
import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
spec = importlib.util.spec_from_file_location("figures", os.path.join(ROOT, "scripts", "figures.py"))
figures = importlib.util.module_from_spec(spec)
spec.loader.exec_module(figures)


class Figures(unittest.TestCase):
    def test_figures_match_the_references(self):
        xylo = os.environ.get("XYLO_BIN")
        self.assertTrue(xylo, "XYLO_BIN must point at the xylo binary")
        out = tempfile.mkdtemp(prefix="xylo-figures-")
        failed = []
        for name in figures.FIGURES:
            with self.subTest(figure=name):
                failed.append(name)  # until it is shown to match
                path = os.path.join(out, f"{name}.png")
                subprocess.run(figures.command(xylo, os.path.join(ROOT, "configs", "kawai2000"), name, path),
                               check=True, timeout=120)
                new = np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)
                ref = np.asarray(Image.open(os.path.join(ROOT, "docs", "figures", f"{name}.png")).convert("RGB"),
                                 dtype=np.int16)
                self.assertEqual(new.shape, ref.shape)
                diff = np.abs(new - ref)
                large = float((diff.max(axis=2) > 8).mean())
                ok = diff.mean() < 0.5 and large <= 0.002
                if not ok:
                    Image.fromarray(np.clip(diff * 8, 0, 255).astype(np.uint8)).save(
                        os.path.join(out, f"{name}-diff.png"))
                self.assertTrue(ok, f"{name}: mean difference {diff.mean():.3f} levels, {100 * large:.3f} % of "
                                    f"pixels off by > 8; the new picture and its difference are in {out}")
                failed.remove(name)

        if not failed:  # a failure keeps the pictures and their differences to look at
            shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
