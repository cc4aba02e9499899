#!/usr/bin/python3
"""A picture of a cut part's FE mesh as ParaView shows one: its surface coloured by a cell field,
with glyphs of the fibre axis L of the elements at the surface.

The part: a 60 x 300 x 24 mm board sawn flat 80 mm from the pith of a log with wavy grain (amplitude
0.12, wavelength 100 mm) and a spiral of 1:25, cut by `xylo cut --outputs tet`. Its .vtu is read
back with meshio (Debian's python3-meshio); the surface is the tetrahedra's faces that belong to
one element only; each face is coloured by its element's slope of grain (the angle between L and
the board's long axis, degrees: what a grader measures) and shaded by its normal; L is drawn as
a line through the centre of a surface face in every 28-pixel cell of the picture. Drawn with Pillow, in an oblique view.

Usage: scripts/plot_fe_axes.py [--build build] [--out docs/figures/board-fibre-axes.png] [--keep DIR]
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

import meshio
import numpy as np
from PIL import Image, ImageDraw, ImageFont

LOG = """xylo = 1
seed = 3
[log]
length_mm = 600
[rings]
years = 60
width_mm = 3
[grain]
spiral = 0.04
[grain.wavy]
amplitude = 0.12
wavelength_mm = 100
"""

# Viridis, sampled at 9 points (matplotlib's colour map, as ParaView offers it).
VIRIDIS = [(68, 1, 84), (71, 44, 122), (59, 81, 139), (44, 113, 142), (33, 144, 141),
           (39, 173, 129), (92, 200, 99), (170, 220, 50), (253, 231, 37)]


def colormap(t):
    t = min(max(t, 0.0), 1.0) * (len(VIRIDIS) - 1)
    i = min(int(t), len(VIRIDIS) - 2)
    f = t - i
    return tuple(int(round(VIRIDIS[i][k] * (1 - f) + VIRIDIS[i + 1][k] * f)) for k in range(3))


def board_obj(path, size):
    lo = [-s / 2 for s in size]
    hi = [s / 2 for s in size]
    pts = [(hi[0] if c & 1 else lo[0], hi[1] if c & 2 else lo[1], hi[2] if c & 4 else lo[2]) for c in range(8)]
    quads = [(0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)]
    with open(path, "w") as f:
        for p in pts:
            f.write("v %g %g %g\n" % p)
        for q in quads:
            f.write("f %d %d %d %d\n" % tuple(i + 1 for i in q))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("--build", default=os.path.join(root, "build"))
    ap.add_argument("--out", default=os.path.join(root, "docs", "figures", "board-fibre-axes.png"))
    ap.add_argument("--keep", help="keep the cut's files in this folder")
    args = ap.parse_args()
    xylo = os.path.join(args.build, "tools", "xylo")

    work = args.keep or tempfile.mkdtemp(prefix="xylo_fe_axes_")
    os.makedirs(work, exist_ok=True)
    log = os.path.join(work, "wavy-log.toml")
    with open(log, "w") as f:
        f.write(LOG)
    size = (60.0, 300.0, 24.0)
    board_obj(os.path.join(work, "board.obj"), size)
    out = os.path.join(work, "cut")
    subprocess.run([xylo, "cut", log, "--mesh", os.path.join(work, "board.obj"), "-o", out, "--outputs", "tet",
                    "--sawing", "flat", "--pith-distance", "80", "--tet-size", "6", "--tet-linear"], check=True)
    mesh = meshio.read(os.path.join(out, "board.vtu"))
    tets = None
    for i, block in enumerate(mesh.cells):
        if block.type.startswith("tetra"):
            tets, block_index = block.data[:, :4], i
    L = np.asarray(mesh.cell_data["L"][block_index])
    P = np.asarray(mesh.points)

    # The surface: faces (sorted corner triples) that one element only has, outward.
    faces = {}
    for e, t in enumerate(tets):
        for skip in range(4):
            tri = [t[k] for k in range(4) if k != skip]
            key = tuple(sorted(tri))
            if key in faces:
                faces[key] = None
            else:
                faces[key] = (e, tri, t[skip])
    surface = []
    for v in faces.values():
        if v is None:
            continue
        e, tri, opposite = v
        a, b, c = P[tri[0]], P[tri[1]], P[tri[2]]
        n = np.cross(b - a, c - a)
        if np.dot(n, P[opposite] - a) > 0:  # the fourth corner is inside: turn the normal out
            n = -n
        surface.append((e, (a, b, c), n / np.linalg.norm(n)))

    # Slope of grain of each element: the angle of L to the board's long axis (y of its frame).
    slope = np.degrees(np.arccos(np.clip(np.abs(L[:, 1]), 0, 1)))
    s_max = max(1.0, math.ceil(float(slope.max())))

    # An oblique view: turn about y (azimuth), then tilt about x (elevation); the board lies along
    # the picture's width.
    az, el = math.radians(16), math.radians(30)
    rot_y = np.array([[math.cos(az), 0, math.sin(az)], [0, 1, 0], [-math.sin(az), 0, math.cos(az)]])
    rot_x = np.array([[1, 0, 0], [0, math.cos(el), -math.sin(el)], [0, math.sin(el), math.cos(el)]])
    # The board's long axis (y) across the picture: y -> screen x.
    to_screen = np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]], dtype=float)
    view = rot_x @ rot_y @ to_screen
    # view maps part coordinates to (screen x right, screen y up, depth towards the viewer)
    W, H, margin = 1400, 500, 50
    pts2 = (view @ P.T).T
    lo, hi = pts2.min(axis=0), pts2.max(axis=0)
    scale = min((W - 2 * margin - 160) / (hi[0] - lo[0]), (H - 2 * margin - 40) / (hi[1] - lo[1]))

    def project(p):
        q = view @ p
        return (margin + (q[0] - lo[0]) * scale, H - margin - (q[1] - lo[1]) * scale, q[2])

    img = Image.new("RGB", (W, H), (82, 87, 110))  # ParaView's background
    draw = ImageDraw.Draw(img)
    light = view.T @ np.array([0.3, 0.5, 1.0])
    light /= np.linalg.norm(light)
    eye = view.T @ np.array([0, 0, 1.0])
    drawn = []
    for e, tri, n in surface:
        if np.dot(n, eye) <= 0:
            continue  # facing away
        corners = [project(p) for p in tri]
        depth = sum(c[2] for c in corners) / 3
        drawn.append((depth, e, corners, n))
    drawn.sort(key=lambda d: d[0])
    for depth, e, corners, n in drawn:
        shade = 0.55 + 0.45 * max(0.0, float(np.dot(n, light)))
        r, g, b = colormap(slope[e] / s_max)
        fill = (int(r * shade), int(g * shade), int(b * shade))
        draw.polygon([(c[0], c[1]) for c in corners], fill=fill, outline=fill)

    # Glyphs: L through the centroid of visible surface faces, thinned to one per 28-pixel cell of the
    # picture, on the faces seen well (not edge-on).
    seen = set()
    glyph_mm = 10.0
    for depth, e, corners, n in drawn[::-1]:
        if np.dot(n, eye) < 0.6:
            continue
        face_centre = (np.array(corners)[:, :2]).mean(axis=0)
        cell = tuple(np.floor(face_centre / 28.0).astype(int))
        if cell in seen:
            continue
        seen.add(cell)
        d = L[e] - n * np.dot(L[e], n)  # L as it lies in the face (shorter where it dives out of it)
        a = project(np.zeros(3))
        b = project(d * glyph_mm)
        dx, dy = b[0] - a[0], b[1] - a[1]
        draw.line([(face_centre[0] - dx / 2, face_centre[1] - dy / 2), (face_centre[0] + dx / 2, face_centre[1] + dy / 2)],
                  fill=(250, 250, 250), width=2)

    font_path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
    font = ImageFont.truetype(font_path, 18) if os.path.exists(font_path) else ImageFont.load_default()
    small = ImageFont.truetype(font_path, 15) if os.path.exists(font_path) else ImageFont.load_default()
    # Colour bar.
    bx, by, bw, bh = W - 120, 90, 26, H - 200
    for i in range(bh):
        draw.line([(bx, by + bh - i), (bx + bw, by + bh - i)], fill=colormap(i / (bh - 1)))
    draw.rectangle([bx, by, bx + bw, by + bh], outline=(230, 230, 230))
    for k in range(5):
        v = s_max * k / 4
        y = by + bh - bh * k / 4
        draw.line([(bx + bw, y), (bx + bw + 6, y)], fill=(230, 230, 230))
        draw.text((bx + bw + 10, y - 9), "%.1f°" % v, fill=(240, 240, 240), font=small)
    draw.text((bx - 40, by - 50), "slope of grain", fill=(240, 240, 240), font=small)
    draw.text((bx - 40, by - 32), "(L to the board)", fill=(240, 240, 240), font=small)
    n_el = len(tets)
    draw.text((margin, 14), "board.vtu: %d tetrahedra; L per element (white: as it lies in the face); wavy grain "
              "0.12 / 100 mm, spiral 1:25" % n_el, fill=(245, 245, 245), font=font)
    draw.text((margin, 40), "flat-sawn: the wavy grain dives in and out of the wide face (the colour), "
              "the spiral turns it in the face", fill=(220, 220, 225), font=small)
    img.save(args.out)
    print("wrote %s (%d elements, slope of grain %.2f–%.2f°)" % (args.out, n_el, slope.min(), slope.max()))


if __name__ == "__main__":
    sys.exit(main())
