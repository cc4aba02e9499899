#!/usr/bin/python3
"""Regenerates docs/figures/: the paper's figures 5, 6, 7 and 9 made by xylo's own commands.

Kawai 2000's figures show faces of virtual logs: tangential faces of diffuse- and ring-porous
wood with straight, spiral and wavy grain (5, 6), rings with the fibre brightness shift (7), and
the chatoyancy of wavy grain on a radial face under three light angles (9). Each picture here is
one `xylo slice` of a preset in configs/kawai2000/. tests/cli/test_figures.py re-renders them and
compares with the stored ones. Also fit-fig5-wavy.png: `xylo fit` of figure 5c's face (a plot,
not compared by the test: its text depends on the fonts installed).

Usage: scripts/figures.py [--build build] [--out docs/figures]
"""
import argparse
import os
import subprocess
import sys
import tempfile

# The faces the presets' [bake] regions describe: the tangential plane x = 26.25 mm (y 100–160,
# z −20–20) and the radial plane z = 0 from the pith out (x 0–60).
TANGENTIAL = ["--origin", "26.25,130,0", "--normal", "1,0,0", "--size", "40,60", "--px", "400"]
RADIAL = ["--origin", "30,130,0", "--normal", "0,0,1", "--size", "60,60", "--px", "480"]
# Figures 5–7 show the reflectance itself: frontal light, no specular.
FLAT = ["--grey", "--light", "0", "--kd", "1", "--ks", "0"]
# Figure 9: view along the normal, 30 % specular, light at δ.
MOKU = ["--grey", "--view", "0,0,1", "--kd", "0.7", "--ks", "0.3", "--shininess", "20"]

FIGURES = {
    "fig5-straight": ("fig5-straight", TANGENTIAL + FLAT),
    "fig5-spiral": ("fig5-spiral", TANGENTIAL + FLAT),
    "fig5-wavy": ("fig5-wavy", TANGENTIAL + FLAT),
    "fig6-straight": ("fig6-straight", TANGENTIAL + FLAT),
    "fig6-spiral": ("fig6-spiral", TANGENTIAL + FLAT),
    "fig6-wavy": ("fig6-wavy", TANGENTIAL + FLAT),
    "fig7-shift": ("fig7-shift", TANGENTIAL + FLAT),
    "fig9-moku-up": ("fig9-moku", RADIAL + MOKU + ["--light", "7.2"]),
    "fig9-moku-normal": ("fig9-moku", RADIAL + MOKU + ["--light", "0"]),
    "fig9-moku-down": ("fig9-moku", RADIAL + MOKU + ["--light", "-7.2"]),
}


def command(xylo, configs, name, out):
    preset, args = FIGURES[name]
    return [xylo, "slice", os.path.join(configs, f"{preset}.toml"), *args, "--spp", "4", "--png", out, "-q"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("--build", default=os.path.join(root, "build"))
    ap.add_argument("--out", default=os.path.join(root, "docs", "figures"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    xylo = os.path.join(a.build, "tools", "xylo")
    for name in FIGURES:
        out = os.path.join(a.out, f"{name}.png")
        subprocess.run(command(xylo, os.path.join(root, "configs", "kawai2000"), name, out), check=True)
        print(out)
    # `xylo fit` of figure 5c's face: its EXR, fitted back to the preset's wavy grain.
    with tempfile.TemporaryDirectory() as tmp:
        exr = os.path.join(tmp, "fig5-wavy.exr")
        subprocess.run([xylo, "slice", os.path.join(root, "configs", "kawai2000", "fig5-wavy.toml"), *TANGENTIAL,
                        "-o", exr, "-q"], check=True)
        out = os.path.join(a.out, "fit-fig5-wavy.png")
        subprocess.run([xylo, "fit", "--image", exr, "--plot", out, "-q"], check=True)
        print(out)


if __name__ == "__main__":
    sys.exit(main())
