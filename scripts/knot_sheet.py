#!/usr/bin/python3
"""Makes docs/knots.png, the knots' reference sheet (issue 19): long faces of 1.4 m logs of the
scots-pine and norway-spruce presets (whorls) and of white-oak (scattered knots), and close-ups of
one live and one dead pine knot (found with `xylo knots --json`), each as `xylo slice` shades it
and as the LIC picture of its fibre flow. Every picture is `xylo slice`'s own PNG; this script
only places them and writes the labels. Usage: scripts/knot_sheet.py [--build build] [OUT.png]"""
import argparse
import json
import math
import os
import subprocess
import tempfile

from PIL import Image, ImageDraw, ImageFont

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LOG_MM = 1400                  # each log's length
FACE_LONG, FACE_ACROSS = 1000, 110  # the boards, mm: along the tree axis (the picture's width) and across
FACE_PX = 1200                 # their length in pixels (0.83 mm per pixel)
CLOSE_MM, CLOSE_PX = 44, 285   # the close-ups


def config(tmp, name, species, seed):
    path = os.path.join(tmp, name + ".toml")
    with open(path, "w") as f:
        f.write('xylo = 1\nspecies = "%s"\nseed = %d\n[log]\nlength_mm = %d\n[rings]\nyears = 40\n' % (species, seed, LOG_MM))
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("out", nargs="?", default=os.path.join(ROOT, "docs", "knots.png"))
    opts = ap.parse_args()
    xylo = os.path.join(opts.build, "tools", "xylo")

    def slice_(cfg, png, *args, lic=None):
        cmd = [xylo, "slice", cfg, *args, "-o", png[:-4] + ".exr", "--png", png, "--quiet"]
        if lic:
            cmd += ["--lic", lic]
        subprocess.run(cmd, check=True)

    font = ImageFont.load_default()
    with tempfile.TemporaryDirectory(prefix="xylo_knots_") as tmp:
        pine = config(tmp, "pine", "scots-pine", 11)
        spruce = config(tmp, "spruce", "norway-spruce", 4)
        oak = config(tmp, "oak", "white-oak", 3)  # (a seed with 6 branches in the log: 3 a metre on average)
        size = "%d,%d" % (FACE_LONG, FACE_ACROSS)
        centre = str(LOG_MM / 2)

        def branches(cfg):
            return json.loads(subprocess.run([xylo, "knots", cfg, "--json"], check=True, capture_output=True,
                                             text=True).stdout)["branches"]

        def facing(cfg):
            """The azimuth (5° steps) facing the most branches within the face's height, ±30°."""
            lo, hi = LOG_MM / 2 - FACE_LONG / 2, LOG_MM / 2 + FACE_LONG / 2
            az = [b["azimuth_deg"] for b in branches(cfg) if lo < b["y_mm"] < hi]
            near = lambda a: sum(1 for x in az if abs((x - a + 180) % 360 - 180) < 30)
            return max(range(0, 360, 5), key=lambda d: (near(d), -d))

        faces = []
        for label, cfg, distance in (("scots-pine", pine, 25), ("norway-spruce", spruce, 25), ("white-oak", oak, 20)):
            a = facing(cfg)
            across = "%.6f,0,%.6f" % (-math.sin(math.radians(a)), math.cos(math.radians(a)))  # the tree axis lies along the picture
            faces.append(("%s: flat-sawn, %d mm from the pith, facing %d°" % (label, distance, a), cfg,
                          ["--preset", "tangential", "--distance", str(distance), "--azimuth", str(a), "--up", across]))
        a = facing(pine)
        faces.insert(1, ("scots-pine: quarter-sawn through the pith, facing %d° (spike knots)" % a, pine,
                         ["--preset", "radial", "--azimuth", str(a),
                          "--up", "%.6f,0,%.6f" % (math.cos(math.radians(a)), math.sin(math.radians(a)))]))
        face_png = []
        for i, (label, cfg, args) in enumerate(faces):
            png = os.path.join(tmp, "face%d.png" % i)
            slice_(cfg, png, *args, "--height", centre, "--size", size, "--px", str(FACE_PX))
            face_png.append((label, png))

        # Close-ups of a pine knot where it is live and where it is dead, on the flat-sawn face
        # through its axis at that distance from the pith, centred on the axis.
        listed = branches(pine)
        inside = [b for b in listed if 300 < b["y_mm"] < LOG_MM - 300 and isinstance(b["live_to_mm"], float)
                  and isinstance(b["dead_to_mm"], float)]
        b = max(inside, key=lambda b: b["radius_at_death_mm"])
        close = []
        for kind, r in (("live", 0.6 * b["live_to_mm"]), ("dead", 0.5 * (b["live_to_mm"] + b["dead_to_mm"]))):
            # The axis at r (docs/knots.md): y(r) = y0 + D sqrt(r) + E r, θ(r) = θ0 + G ln(1 + r / 1 mm).
            yc = b["y_mm"] + b["rise"] * math.sqrt(r) + b["slope"] * r
            theta = b["azimuth_deg"] + math.degrees(b["twist"] * math.log1p(r))
            png, lic = os.path.join(tmp, kind + ".png"), os.path.join(tmp, kind + "-lic.png")
            slice_(pine, png, "--preset", "tangential", "--azimuth", "%.4f" % theta, "--distance", "%.3f" % r,
                   "--height", "%.3f" % yc, "--size", "%d,%d" % (CLOSE_MM, CLOSE_MM), "--px", str(CLOSE_PX), lic=lic)
            close.append(("%s knot, %.0f mm from the pith" % (kind, r), png, lic))

        face_h = Image.open(face_png[0][1]).height
        label_h, pad = 16, 12
        width = FACE_PX + 2 * pad
        height = 30 + len(face_png) * (label_h + face_h + pad) + label_h + CLOSE_PX + pad
        sheet = Image.new("RGB", (width, height), "white")
        draw = ImageDraw.Draw(sheet)
        draw.text((pad, 8), "xylo knots (issue 19): %d x %d mm boards of %.1f m logs of 40 rings (the tree axis "
                  "left to right, %.2f mm a pixel); a live and a dead pine knot, %d mm, shaded and as the fibre flow (LIC)"
                  % (FACE_LONG, FACE_ACROSS, LOG_MM / 1000, FACE_LONG / FACE_PX, CLOSE_MM), fill="black", font=font)
        y = 30
        for label, png in face_png:
            draw.text((pad, y), label, fill="black", font=font)
            sheet.paste(Image.open(png).convert("RGB"), (pad, y + label_h))
            y += label_h + face_h + pad
        x = pad
        for label, png, lic in close:
            draw.text((x, y), label, fill="black", font=font)
            sheet.paste(Image.open(png).convert("RGB"), (x, y + label_h))
            sheet.paste(Image.open(lic).convert("RGB"), (x + CLOSE_PX + pad // 2, y + label_h))
            x += 2 * CLOSE_PX + pad // 2 + pad
        sheet.save(opts.out)
    print("wrote", opts.out)


if __name__ == "__main__":
    main()
