#!/usr/bin/env python3
"""Cut downloaded chairs whole, one `xylo cut` each, and tabulate what it took.

The chairs are folders of part meshes as furniture datasets ship them, e.g. a checkout of
the public dataset tienvsfu/3d-chairs (`data/in/<id>/objs/original-*.obj`, metres, faces
stored twice, open ends). Each chair is cut with every one of its meshes in one command:

    xylo cut CONFIG --mesh ... --mesh-units m --repair --skip-unrepairable --grow-log -o OUT/<id>

with the default outputs (vdb, glb, exr, tet), and timed with /usr/bin/time for its peak
memory. The table (Markdown, as the README has it) gives per chair: the exit code, the parts
cut and skipped (cutlist.json), the log it grew to, the seconds, the peak resident memory and
the disk of its folder; `--json` also writes the rows, and OUT/<id>-report.json is each cut's
--report (where the time went).

    scripts/cut_chairs.py --dataset ~/3d-chairs --chairs 2323,37108 --out /tmp/chairs-cut

A chair's folder is removed after it is measured unless --keep (a chair's outputs are a GB).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def chair_meshes(dataset: Path, chair: str):
    """The chair's part meshes: data/in/<id>/objs/original-*.obj, or <id>/original-*.obj."""
    for folder in (dataset / "data" / "in" / chair / "objs", dataset / chair / "objs", dataset / chair):
        meshes = sorted(folder.glob("original-*.obj"), key=lambda p: [int(t) if t.isdigit() else t
                                                                      for t in re.split(r"(\d+)", p.name)])
        if meshes:
            return meshes
    return []


def du(path: Path) -> int:
    total = 0
    for root, _, files in os.walk(path):
        for f in files:
            total += (Path(root) / f).stat().st_size
    return total


def cut_chair(xylo: str, config: str, meshes, out: Path, extra):
    cmd = ["/usr/bin/time", "-v", xylo, "cut", config]
    for m in meshes:
        cmd += ["--mesh", str(m)]
    report = out.parent / (out.name + "-report.json")
    cmd += ["--mesh-units", "m", "--repair", "--skip-unrepairable", "--grow-log", "-o", str(out), "-q",
            "--report", str(report)] + extra
    start = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.monotonic() - start
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr)
    row = {"exit": r.returncode, "seconds": round(seconds, 1), "peak_mb": int(rss.group(1)) // 1024 if rss else None,
           "meshes": len(meshes), "cut": 0, "skipped": 0, "disk_mb": 0, "log": "", "error": ""}
    listing = out / "cutlist.json"
    if r.returncode == 0 and listing.exists():
        j = json.loads(listing.read_text())
        row["cut"] = len(j["parts"])
        row["skipped"] = len(j["skipped"])
        row["skipped_names"] = [s["name"] for s in j["skipped"]]
        row["log"] = "%d rings, %g mm" % (j["log"]["rings_years"], j["log"]["length_mm"])
        row["disk_mb"] = round(du(out) / 1e6)
    else:
        lines = [l for l in r.stderr.splitlines() if l.startswith("xylo") or "rror" in l]
        row["error"] = lines[-1][:300] if lines else "no message (status %d)" % r.returncode
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dataset", required=True, type=Path, help="a checkout of tienvsfu/3d-chairs (or a folder of chairs)")
    ap.add_argument("--chairs", required=True, help="comma-separated chair ids")
    ap.add_argument("--out", required=True, type=Path, help="where each chair's folder goes")
    ap.add_argument("--xylo", default=str(ROOT / "build" / "tools" / "xylo"))
    ap.add_argument("--config", default=str(ROOT / "configs" / "furniture" / "oak-log.toml"))
    ap.add_argument("--keep", action="store_true", help="keep each chair's outputs")
    ap.add_argument("--json", type=Path, help="also write the rows as JSON")
    ap.add_argument("extra", nargs="*", help="more xylo cut arguments (after --)")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    rows = {}
    failed = False
    print("| chair | meshes | parts cut | skipped | log grown to | s | peak memory | disk |")
    print("|---|---|---|---|---|---|---|---|")
    for chair in [c.strip() for c in a.chairs.split(",") if c.strip()]:
        meshes = chair_meshes(a.dataset, chair)
        if not meshes:
            sys.exit(f"cut_chairs: {a.dataset}: chair {chair} has no original-*.obj")
        out = a.out / chair
        if out.exists():
            shutil.rmtree(out)
        row = cut_chair(a.xylo, a.config, meshes, out, a.extra)
        rows[chair] = row
        if row["exit"] != 0:
            failed = True
            print(f"| {chair} | {row['meshes']} | exit {row['exit']}: {row['error']} | | | {row['seconds']} | "
                  f"{row['peak_mb']} MB | |", flush=True)
        else:
            print(f"| {chair} | {row['meshes']} | {row['cut']} | {row['skipped']} | {row['log']} | {row['seconds']:.0f} | "
                  f"{row['peak_mb'] / 1024:.2f} GB | {row['disk_mb'] / 1000:.2f} GB |", flush=True)
        if not a.keep and out.exists():
            shutil.rmtree(out)
    if a.json:
        a.json.write_text(json.dumps(rows, indent=2) + "\n")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
