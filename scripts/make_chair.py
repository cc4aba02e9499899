#!/usr/bin/python3
"""Writes the small chair of configs/furniture/ as OBJ meshes, in the chair's own frame (mm, y up,
the seat's front edge toward +z): the project's own furniture, so that `xylo cut` has parts to cut
that anyone can regenerate.

  legs.obj    four legs, 40 × 440 × 40 mm boxes (one file, four components: legs, legs-2, ...)
  rails.obj   four round rails (stretchers) between the legs, 24 mm across, 32-sided prisms
  seat.obj    the seat, a 420 × 22 × 400 mm board on the legs
  back.obj    two back posts (35 × 420 × 35) and three slats (300 × 60 × 15 boards)

Usage: scripts/make_chair.py [OUT_DIR]   (default: configs/furniture)
"""
import math
import os
import sys


def box(lo, hi):
    pts = [(hi[0] if c & 1 else lo[0], hi[1] if c & 2 else lo[1], hi[2] if c & 4 else lo[2]) for c in range(8)]
    quads = [(0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)]  # outward
    return pts, quads


def rod(a, b, radius, sides=32):
    """A prism of `sides` around the segment a-b (along one axis of the frame)."""
    axis = [b[k] - a[k] for k in range(3)]
    k = max(range(3), key=lambda i: abs(axis[i]))
    u, v = [(k + 1) % 3, (k + 2) % 3]
    pts = []
    for end in (a, b):
        for i in range(sides):
            t = 2 * math.pi * i / sides
            p = list(end)
            p[u] += radius * math.cos(t)
            p[v] += radius * math.sin(t)
            pts.append(tuple(p))
    faces = []
    for i in range(sides):
        j = (i + 1) % sides
        faces.append((i, j, sides + j))
        faces.append((i, sides + j, sides + i))
    faces.append(tuple(reversed(range(sides))))
    faces.append(tuple(range(sides, 2 * sides)))
    if volume(pts, faces) < 0:  # the segment runs against its axis: turn every face outward
        faces = [tuple(reversed(q)) for q in faces]
    return pts, faces


def write(path, shapes, comment):
    with open(path, "w") as f:
        f.write("# %s (written by scripts/make_chair.py; mm, y up)\n" % comment)
        base = 1
        for pts, faces in shapes:
            for p in pts:
                f.write("v %.4f %.4f %.4f\n" % p)
            for q in faces:
                f.write("f " + " ".join(str(base + i) for i in q) + "\n")
            base += len(pts)


def volume(pts, faces):
    v = 0.0
    for q in faces:
        for i in range(1, len(q) - 1):
            a, b, c = pts[q[0]], pts[q[i]], pts[q[i + 1]]
            v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]))
    return v / 6


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "configs", "furniture"))
    os.makedirs(out, exist_ok=True)
    x, z = 190.0, 180.0  # leg centres at (±x, ±z)
    legs = [box((sx * x - 20, 0, sz * z - 20), (sx * x + 20, 440, sz * z + 20)) for sx in (-1, 1) for sz in (1, -1)]
    rails = [rod((-x + 20, 150, sz * z), (x - 20, 150, sz * z), 12) for sz in (1, -1)] + \
            [rod((sx * x, 120, -z + 20), (sx * x, 120, z - 20), 12) for sx in (-1, 1)]
    seat = [box((-210, 440, -200), (210, 462, 200))]
    back = [box((sx * x - 17.5, 462, -z - 17.5), (sx * x + 17.5, 882, -z + 17.5)) for sx in (-1, 1)] + \
           [box((-150, y, -z - 7.5), (150, y + 60, -z + 7.5)) for y in (560, 680, 800)]
    for name, shapes, what in (("legs.obj", legs, "four legs"), ("rails.obj", rails, "four round rails"),
                               ("seat.obj", seat, "the seat"), ("back.obj", back, "two back posts and three slats")):
        for pts, faces in shapes:
            assert volume(pts, faces) > 0, name
        write(os.path.join(out, name), shapes, what)
        print("wrote", os.path.join(out, name))


if __name__ == "__main__":
    main()
