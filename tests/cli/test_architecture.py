"""The tree is what docs/architecture.md says it is: one library per folder of lib/xylo/, each
including and linking only the folders its row names, no build file reaching into another
folder's sources, no library file over 800 lines without its reason written at its top.

Run from tests/cli: /usr/bin/python3 -m unittest test_architecture. Standard library only; reads
the working tree (no build needed).
"""

import re
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LIB = ROOT / "lib" / "xylo"
PAGE = ROOT / "docs" / "architecture.md"
INCLUDE = re.compile(r'^\s*#\s*include\s+"xylo/([a-z_]+)/', re.M)
LINKS = re.compile(r"target_link_libraries\(\s*(xylo_[a-z_]+)([^)]*)\)", re.S)
MAX_LINES = 800
# A long file says why at its top (within its first 30 lines), in these words.
LONG_REASON = "Over 800 lines because"


def table(page=PAGE):
    """{folder: set of folders it uses} from the page's table."""
    rows = {}
    for line in page.read_text().splitlines():
        m = re.match(r"^\|\s*`([a-z_]+)/`\s*\|([^|]*)\|([^|]*)\|(?:([^|]*)\|)?\s*$", line)
        if m:
            uses = {u.strip() for u in m.group(3).split(",") if u.strip() not in ("", "—")}
            rows[m.group(1)] = uses
    return rows


def closure(rows, folder):
    seen, todo = set(), list(rows.get(folder, ()))
    while todo:
        f = todo.pop()
        if f not in seen:
            seen.add(f)
            todo.extend(rows.get(f, ()))
    return seen


def folders():
    return sorted(p.name for p in LIB.iterdir() if p.is_dir())


def sources(folder):
    return sorted(p for p in (LIB / folder).rglob("*") if p.suffix in (".h", ".cpp"))


class Architecture(unittest.TestCase):
    def test_every_folder_has_a_row_and_every_row_a_folder(self):
        rows = table()
        self.assertTrue(rows, f"{PAGE}: no table of folders")
        self.assertEqual(sorted(rows), folders(), "docs/architecture.md's rows against lib/xylo/'s folders")
        for f, uses in rows.items():
            self.assertLessEqual(uses, set(rows), f"{f}/ uses a folder that has no row")

    def test_the_readme_names_each_folders_job_as_the_page_does(self):
        def jobs(page):
            out = {}
            for line in page.read_text().splitlines():
                m = re.match(r"^\|\s*`([a-z_]+)/`\s*\|([^|]*)\|([^|]*)\|", line)
                if m:
                    out[m.group(1)] = (m.group(2).strip(), m.group(3).strip())
            return out
        self.assertEqual(jobs(ROOT / "README.md"), jobs(PAGE), "README's Architecture table against docs/architecture.md")

    def test_no_folder_uses_one_above_it(self):
        rows = table()
        for f in rows:
            self.assertNotIn(f, closure(rows, f), f"{f}/ reaches itself through its uses: a circle")

    def test_includes_are_of_the_folders_a_row_names(self):
        rows = table()
        wrong = []
        for f in rows:
            allowed = closure(rows, f) | {f}
            for src in sources(f):
                for used in INCLUDE.findall(src.read_text()):
                    if used not in allowed:
                        wrong.append(f"{src.relative_to(ROOT)} includes xylo/{used}/ (its row: {sorted(rows[f])})")
        self.assertEqual(wrong, [])

    def test_each_library_links_the_folders_its_row_names(self):
        rows = table()
        for f, uses in rows.items():
            cmake = (LIB / f / "CMakeLists.txt").read_text()
            linked = set()
            for target, rest in LINKS.findall(cmake):
                self.assertEqual(target, f"xylo_{f}", f"lib/xylo/{f}/CMakeLists.txt links {target}")
                linked |= {n[len("xylo_"):] for n in re.findall(r"\bxylo_[a-z_]+", rest)}
            self.assertEqual(linked, uses, f"lib/xylo/{f}/CMakeLists.txt links xylo_{sorted(linked)}; "
                                           f"docs/architecture.md's row says {sorted(uses)}")

    def test_no_build_file_compiles_another_folders_sources(self):
        wrong = []
        for cmake in ROOT.rglob("CMakeLists.txt"):
            rel = cmake.relative_to(ROOT)
            if rel.parts[0] in ("build",) or rel.parts[0].startswith("build"):
                continue
            text = cmake.read_text()
            for m in re.finditer(r"lib/xylo/([a-z_]+)/[\w/]*\.(?:cpp|h)", text):
                if rel.parent != Path("lib/xylo") / m.group(1):
                    wrong.append(f"{rel} names {m.group(0)}")
            if "TARGET_OBJECTS" in text:
                wrong.append(f"{rel} takes another target's objects")
        self.assertEqual(wrong, [])

    def test_long_files_say_why(self):
        wrong = []
        for f in folders():
            for src in sources(f):
                lines = src.read_text().splitlines()
                if len(lines) > MAX_LINES and not any(LONG_REASON in l for l in lines[:30]):
                    wrong.append(f"{src.relative_to(ROOT)}: {len(lines)} lines")
        self.assertEqual(wrong, [], f"over {MAX_LINES} lines without '{LONG_REASON}' at the top")

    def test_the_library_neither_draws_nor_reads_flags_of_its_own(self):
        # Terminal escapes belong to tools/ (the progress bar); the library reports to a Reporter.
        wrong = []
        for f in folders():
            for src in sources(f):
                for n, line in enumerate(src.read_text().splitlines(), 1):
                    if "\\033[" in line or "\\x1b[" in line:
                        wrong.append(f"{src.relative_to(ROOT)}:{n}: a terminal escape")
        self.assertEqual(wrong, [])

    def test_the_library_names_its_parameters_and_the_command_line_maps_them(self):
        # A message about an option names the library's parameter ("MeshIntakeOptions::repair"),
        # through xylo::option or InputError::forParameter, and the front end spells it (the
        # command line's --repair); no string of the library's code names a flag itself, and
        # tools/args.cpp's flagOf has a flag for every name the library gives. The config
        # schema's documentation rows are exempt: they are docs/config.md, the manual of the
        # command line's config, where `--set` and `--species` are what the page explains.
        table = (ROOT / "tools" / "args.cpp").read_text()
        mapped = set(re.findall(r'\{"([^"]+)", "--[^"]*"\}', table))
        literal = re.compile(r'"(?:[^"\\\n]|\\.)*"')
        exempt = {LIB / "config" / "schema.cpp"}
        named, flagged = set(), []
        for f in folders():
            for src in sources(f):
                text = src.read_text()
                named |= set(re.findall(r'(?:forParameter|\boption)\(\s*"([^"]+)"', text))
                if src in exempt:
                    continue
                for n, line in enumerate(text.splitlines(), 1):
                    for m in literal.finditer(line):
                        before = literal.sub('""', line[: m.start()])
                        if "//" in before or m.group(0).startswith('"#SBATCH'):
                            continue  # a comment; Slurm's own options
                        if re.search(r"(?<![-\w])--[a-z]", m.group(0)):
                            flagged.append(f"{src.relative_to(ROOT)}:{n}: {m.group(0)}")
        self.assertGreater(len(named), 30, "the scan found the library's parameter names")
        self.assertEqual(sorted(named - mapped), [], "parameters without a flag in tools/args.cpp")
        self.assertEqual(flagged, [], "library strings that name a flag (name the parameter: xylo::option)")


if __name__ == "__main__":
    unittest.main()
