#!/usr/bin/python3
"""Makes docs/species.png: every species preset (xylo species) as an end face, a radial
(quarter-sawn) face and a tangential (flat-sawn) face, each 40 x 40 mm at 0.2 mm per pixel (the
same scale for all), halfway between the pith and the bark of a 30-ring log, shaded by
`xylo slice` (its PNG preview), labelled. Usage: scripts/species_sheet.py [--build build] [OUT.png]"""
import argparse
import os
import subprocess
import sys
import tempfile

from PIL import Image, ImageDraw, ImageFont

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZE_MM, PX = 40, 200


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("out", nargs="?", default=os.path.join(ROOT, "docs", "species.png"))
    a = ap.parse_args()
    xylo = os.path.join(a.build, "tools", "xylo")
    rows = [line.split(None, 1) for line in subprocess.run([xylo, "species"], capture_output=True, text=True,
                                                            check=True).stdout.splitlines() if line.strip()]
    font = ImageFont.load_default()
    label_h, gap = 28, 6
    per_row = 2  # species side by side
    cell_w = 3 * PX + 2 * gap
    sheet_rows = (len(rows) + per_row - 1) // per_row
    sheet = Image.new("RGB", (per_row * cell_w + (per_row + 1) * 16, 40 + sheet_rows * (PX + label_h + 12)), "white")
    draw = ImageDraw.Draw(sheet)
    draw.text((16, 10), "xylo species presets: end | radial (quarter-sawn) | tangential (flat-sawn) faces, each "
              "%d x %d mm (%.1f mm per pixel), 30-ring logs, halfway out from the pith" % (SIZE_MM, SIZE_MM, SIZE_MM / PX),
              fill="black", font=font)
    with tempfile.TemporaryDirectory(prefix="xylo_species_") as tmp:
        for i, (name, rest) in enumerate(rows):
            cfg = os.path.join(tmp, name + ".toml")
            with open(cfg, "w") as f:
                f.write('xylo = 1\nspecies = "%s"\n[log]\nlength_mm = 200\n[rings]\nyears = 30\n' % name)
            # The faces' centre halfway out: 15 rings of the preset's mean width (the resolved config,
            # which --dry-run prints, says it).
            resolved = subprocess.run([xylo, "bake", cfg, "--dry-run"], capture_output=True, text=True, check=True).stdout
            w = next((float(l.split("=")[1]) for l in resolved.splitlines() if l.startswith("width_mm")), 3.0)
            r = 15 * w
            faces = [("end", ["--preset", "end", "--height", "100", "--origin", "%g,100,0" % r]),
                     ("radial", ["--preset", "radial", "--azimuth", "0", "--origin", "%g,100,0" % r]),
                     ("tangential", ["--preset", "tangential", "--azimuth", "0", "--distance", "%g" % r,
                                     "--origin", "%g,100,0" % r])]
            col, row = i % per_row, i // per_row
            x0, y0 = 16 + col * (cell_w + 16), 40 + row * (PX + label_h + 12)
            draw.text((x0, y0), "%s  (%s)" % (name, rest.split("  ")[0].strip()), fill="black", font=font)
            for k, (face, args) in enumerate(faces):
                png = os.path.join(tmp, "%s-%s.png" % (name, face))
                subprocess.run([xylo, "slice", cfg, *args, "--size", "%d,%d" % (SIZE_MM, SIZE_MM), "--px", str(PX),
                                "--spp", "4", "--png", png, "-o", png[:-4] + ".exr", "-q"], check=True)
                sheet.paste(Image.open(png).convert("RGB"), (x0 + k * (PX + gap), y0 + label_h - 12))
            print(name, file=sys.stderr)
    sheet.save(a.out)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
