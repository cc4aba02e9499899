"""Reliability of xylo's files (issue 17), through the built binary in $XYLO_BIN.

- Corruption: 560 damaged copies of a small bake (bit flips at every k-th byte, sliding 8-byte
  overwrites, truncations every k bytes, in the spirit of OpenEXR's file fuzz test), checked by
  `xylo verify` in one run, and a sample of them by `xylo info` and `xylo slice`: no signal, no
  hang, and not one accepted — each is refused by the reader or by the hashes.
- Kills: a bake over an existing good file killed by SIGKILL at 24 moments (through its work
  and its writing; up to 60 tries, as a bake may finish before its moment): each time the file
  is either the good one byte for byte or, when the kill came after the rename, a new one that
  verifies — never a part of one — and after the next successful command in the folder no
  temporary is left.

Run with Debian's interpreter:
  XYLO_BIN=$PWD/build/tools/xylo PYTHONPATH=tests/cli /usr/bin/python3 -m unittest -v test_reliability
"""

import json
import os
import random
import signal
import subprocess
import tempfile
import time
import unittest
from pathlib import Path

from cli_util import SLOW, xylo_binary

XYLO = None

# A 5-year log at 1 mm with vessels and rays on: every grid a bake makes, in a file of ~40 kB.
SMALL = """\
xylo = 1
seed = 5

[log]
length_mm = 10

[rings]
years = 5
width_mm = 2

[vessels]
kind = "diffuse"
radius_mm = 0.2
density_per_mm2 = 2

[rays]
density_per_mm2 = 0.2
width_mm = 0.3
height_mm = 3
length_years = 2

[bake]
voxel_mm = 1
"""



def setUpModule():
    global XYLO
    XYLO = xylo_binary()


def run(args, cwd, timeout=600):
    """Runs xylo; returns the CompletedProcess (a hang fails the test through the timeout)."""
    return subprocess.run([XYLO, *map(str, args)], cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=timeout)


def temporaries(folder):
    return sorted(p.name for p in Path(folder).iterdir() if ".xylo-tmp-" in p.name or p.name.startswith(".xylo-cut-"))


def damaged_copies(good):
    """(name, bytes) of every damaged copy: 200 bit flips, 200 overwrites, 160 truncations."""
    rng = random.Random(17)
    n = len(good)
    out = []
    for k in range(200):  # one bit at every (n/200)-th byte, the bit turning with k
        at = k * (n - 1) // 199
        b = bytearray(good)
        b[at] ^= 1 << (k % 8)
        out.append((f"flip-{at}", bytes(b)))
    for k in range(200):  # 8 random bytes sliding over the file (never equal to what was there)
        at = k * (n - 8) // 199
        b = bytearray(good)
        window = bytes(rng.randrange(256) for _ in range(8))
        if window == good[at:at + 8]:
            window = bytes(x ^ 0xFF for x in window)
        b[at:at + 8] = window
        out.append((f"overwrite-{at}", bytes(b)))
    for k in range(160):  # cut every n/160 bytes, from nothing to one byte short
        at = k * (n - 1) // 159
        out.append((f"truncate-{at}", good[:at]))
    return out


class Corruption(unittest.TestCase):
    def test_no_damaged_file_is_accepted(self):
        with tempfile.TemporaryDirectory(prefix="xylo-reliability-") as tmp:
            tmp = Path(tmp)
            (tmp / "log.toml").write_text(SMALL)
            r = run(["bake", "log.toml", "-o", "good.vdb", "-q"], tmp)
            self.assertEqual(r.returncode, 0, r.stderr)
            good = (tmp / "good.vdb").read_bytes()
            self.assertGreater(len(good), 10000)
            r = run(["verify", "good.vdb"], tmp)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

            copies = damaged_copies(good)
            self.assertGreaterEqual(len(copies), 500)
            folder = tmp / "damaged"
            folder.mkdir()
            names = []
            for name, data in copies:
                (folder / f"{name}.vdb").write_bytes(data)
                names.append(f"damaged/{name}.vdb")
            start = time.monotonic()
            r = run(["verify", "--json", *names], tmp, timeout=900)
            seconds = time.monotonic() - start
            self.assertGreaterEqual(r.returncode, 0, f"xylo verify ended by signal {-r.returncode}")
            self.assertEqual(r.returncode, 2, r.stderr)
            reports = json.loads(r.stdout)
            self.assertEqual([x["file"] for x in reports], names)
            accepted = [(x["file"], x["verdict"]) for x in reports if x["verdict"] not in ("damaged", "unreadable")]
            self.assertEqual(accepted, [], "damaged files accepted")
            kinds = {}
            for x in reports:
                key = x["message"].split("(")[0].split(":")[0].strip()
                kinds[key] = kinds.get(key, 0) + 1
            print(f"\n{len(reports)} damaged files refused in {seconds:.1f} s:")
            for k, v in sorted(kinds.items(), key=lambda kv: -kv[1]):
                print(f"  {v:4d}  {k}")
            crashed = sum("reader crashed" in x["message"] for x in reports)
            print(f"  (of them, the reader process crashed on {crashed}; xylo itself never did)")
            self.assertTrue(all(x["message"] for x in reports))

            # The commands that read .vdb files refuse them the same way: exit 2, the file named,
            # nothing written (a sample of 20 spread over the three kinds of damage).
            for name in names[::28]:
                with self.subTest(name=name):
                    r = run(["info", name], tmp, timeout=120)
                    self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
                    self.assertIn(name, r.stderr)
                    r = run(["slice", name, "--preset", "end", "--px", "4", "-o", "s.exr"], tmp, timeout=120)
                    self.assertEqual(r.returncode, 2, r.stderr)
                    self.assertIn(name, r.stderr)
                    self.assertFalse((tmp / "s.exr").exists())


class Kills(unittest.TestCase):
    def test_a_killed_bake_leaves_the_old_file_and_no_debris(self):
        with tempfile.TemporaryDirectory(prefix="xylo-kills-") as tmp:
            tmp = Path(tmp)
            (tmp / "slow.toml").write_text(SLOW)
            out = tmp / "out"
            out.mkdir()
            start = time.monotonic()
            r = run(["bake", "slow.toml", "-o", "out/log.vdb", "-q"], tmp)
            whole = time.monotonic() - start
            self.assertEqual(r.returncode, 0, r.stderr)
            good = (out / "log.vdb").read_bytes()
            rng = random.Random(23)
            kills, finished, committed, attempts, left = 0, 0, 0, 0, set()
            # Kill moments spread over the whole bake, a third of them in its last 40 % (the
            # writing, where a temporary exists), as fractions of the fastest bake seen so far
            # (the first run of a fresh build is the slowest).
            while kills < 24 and attempts < 60:
                attempts += 1
                fraction = rng.uniform(0.6, 0.95) if attempts % 3 == 0 else rng.uniform(0.02, 0.6)
                at = fraction * whole
                began = time.monotonic()
                proc = subprocess.Popen([XYLO, "bake", "slow.toml", "-o", "out/log.vdb", "-q"], cwd=tmp,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                time.sleep(at)
                if proc.poll() is None:
                    proc.send_signal(signal.SIGKILL)
                    kills += 1
                rc = proc.wait(timeout=120)
                if rc == 0:  # it finished first: the new file is the good one now
                    finished += 1
                    whole = min(whole, time.monotonic() - began)
                    good = (out / "log.vdb").read_bytes()
                    self.assertEqual(run(["verify", "out/log.vdb"], tmp).returncode, 0)
                else:
                    self.assertEqual(rc, -signal.SIGKILL)
                    now = (out / "log.vdb").read_bytes()
                    if now != good:
                        # Killed after the rename, before the process ended (the report, the exit):
                        # the new file is complete, never a part of one.
                        committed += 1
                        r = run(["verify", "out/log.vdb"], tmp)
                        self.assertEqual(r.returncode, 0, f"killed at {at:.2f} s: the file changed and "
                                                          f"does not verify: {r.stdout}{r.stderr}")
                        good = now
                left.update(temporaries(out))
            print(f"\n{kills} kills over a {whole:.1f} s bake ({finished} of {attempts} bakes finished first); "
                  f"{committed} killed after their rename, {len(left)} temporaries left behind by them")
            self.assertGreaterEqual(kills, 20)
            self.assertGreater(len(left), 0, "no kill hit the writing: the test did not test the clean-up")
            # The next successful command in the folder removes every dead writer's temporary.
            r = run(["bake", "slow.toml", "-o", "out/small.vdb", "-q", "--region", "0,0,0,2,2,2"], tmp)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(temporaries(out), [])
            self.assertEqual(run(["verify", "out/log.vdb", "out/small.vdb"], tmp).returncode, 0)


if __name__ == "__main__":
    unittest.main()
