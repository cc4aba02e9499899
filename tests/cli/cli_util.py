"""Helpers shared by the CLI suites: the binary under test, a run of it, a PNG's size and a flat PNG."""

import os
import struct
import subprocess
import zlib
from pathlib import Path


# A bake of a few seconds (for the SIGINT and SIGKILL tests): 20 rings, 100 mm, 0.3 mm voxels.
SLOW = """\
xylo = 1
seed = 3

[log]
length_mm = 100

[rings]
years = 20
width_mm = 2

[bake]
voxel_mm = 0.3
"""


def xylo_binary():
    """The xylo binary named by $XYLO_BIN, as an absolute path; a clear error if it is not one."""
    path = os.environ.get("XYLO_BIN")
    if not path:
        raise RuntimeError("XYLO_BIN is not set: point it at the xylo binary, e.g. XYLO_BIN=build/tools/xylo")
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        raise RuntimeError(f"XYLO_BIN={path} is not an executable file")
    return os.path.abspath(path)


def run_xylo(*args, cwd=None, env=None, timeout=300, check=False):
    """`xylo ARGS` (each str()'d) with an empty stdin, its output captured as text; the
    CompletedProcess. With check, an AssertionError naming the command, its exit code and
    output unless it exits 0."""
    r = subprocess.run([xylo_binary(), *map(str, args)], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                       capture_output=True, text=True, timeout=timeout)
    if check and r.returncode != 0:
        raise AssertionError(f"xylo {' '.join(map(str, args))} exited {r.returncode}:\n{r.stdout}\n{r.stderr}")
    return r


def png_size(path):
    """(width, height) from a PNG's IHDR chunk, checking the signature and the chunk's CRC."""
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    length, kind = struct.unpack(">I4s", data[8:16])
    assert kind == b"IHDR"
    body = data[16:16 + length]
    (crc,) = struct.unpack(">I", data[16 + length:20 + length])
    assert zlib.crc32(kind + body) == crc
    return struct.unpack(">II", body[:8])


def png_rgb(width, height, rgb):
    """A PNG of one colour (8-bit RGB), as bytes."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    row = b"\x00" + bytes(rgb) * width
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(row * height)) + chunk(b"IEND", b""))
