"""The repository stands on its own: no file cites a note kept outside it, every relative link
and path the documentation names resolves, and every `docs/model.md eq. N` (or section) a file
cites is one docs/model.md defines.

Run from tests/cli: /usr/bin/python3 -m unittest test_docs. Standard library only; reads the
working tree through `git ls-files` (tracked files and untracked ones git does not ignore, so a
new page counts before it is committed).
"""

import fnmatch
import re
import subprocess
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# Names of notes that live outside the repository. Spelt in pieces so that this file, which a
# check reads like any other, does not name them itself.
OUTSIDE = ["../" + "shared", "MODEL" + ".md", "NOTES" + ".md", "species-data" + ".md", "STYLE" + ".md"]

FENCE = re.compile(r"^\s*(```|~~~)")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
LINK = re.compile(r"!?\[[^\]\n]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
INLINE_CODE = re.compile(r"`[^`\n]*`")
# A path of the repository named in prose or code: not part of a longer path or a URL.
NAMED_PATH = re.compile(r"(?<![\w./~-])((?:docs|configs|scripts)/[\w./*+-]*)")
EQUATION_LABEL = re.compile(r"\s\((\d+)\)\s*$")
EQ_CITE = re.compile(r"\beqs?\.\s*(\d+)(?:\s*[–-]\s*(\d+))?")
# A section cited by name: the page (docs/….md), then one or more quoted names, each after a space,
# a comma or "and".
SECTION_CITE = re.compile(r"(docs/[\w./-]+\.md)((?:(?:\s+|\s*,\s*|\s+and\s+)\"[^\"\n]+\")+)")


def repo_files():
    """Every file of the working tree git knows of or would add, relative to ROOT (posix)."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             cwd=ROOT, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        raise unittest.SkipTest(f"not a git checkout ({e})")
    names = sorted({n for n in out.decode("utf-8").split("\0") if n})
    return [n for n in names if (ROOT / n).is_file()]


FILES = None


def files():
    global FILES
    if FILES is None:
        FILES = repo_files()
    return FILES


def directories():
    dirs = set()
    for name in files():
        parts = name.split("/")[:-1]
        for i in range(1, len(parts) + 1):
            dirs.add("/".join(parts[:i]))
    return dirs


def markdown_files():
    return [n for n in files() if n.endswith(".md")]


def doc_pages():
    """README.md and docs/*.md: the pages whose named paths must resolve."""
    return [n for n in files() if n == "README.md" or re.fullmatch(r"docs/[^/]+\.md", n)]


def prose_lines(text):
    """(line number, line, in a fenced code block) for each line of a markdown text."""
    fenced = False
    for number, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            yield number, line, True
            continue
        yield number, line, fenced


def heading_text(raw):
    """A heading's text as GitHub renders it: code spans kept, links reduced to their text."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", raw)
    return text.replace("`", "").strip()


def slug(text):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = heading_text(text).lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def headings(path):
    """The headings' texts of a markdown file, outside code blocks."""
    out = []
    for _, line, fenced in prose_lines((ROOT / path).read_text(encoding="utf-8")):
        if fenced:
            continue
        m = HEADING.match(line)
        if m:
            out.append(heading_text(m.group(2)))
    return out


def anchors(path):
    """Every anchor GitHub makes for a markdown file's headings (repeats get -1, -2, ...)."""
    seen = {}
    out = set()
    for text in headings(path):
        base = slug(text)
        n = seen.get(base, 0)
        seen[base] = n + 1
        out.add(base if n == 0 else f"{base}-{n}")
    return out


def resolves(relpath):
    """Whether a repository-relative path names a file or a folder of the repository. Globs and
    upper-case placeholders (configs/species/NAME.toml) must match at least one file."""
    relpath = relpath.rstrip("/")
    parts = relpath.split("/")
    if any("*" in p for p in parts) or any(re.fullmatch(r"[A-Z][A-Z0-9_]*(\.[\w.]+)?", p) for p in parts):
        pattern = "/".join(re.sub(r"^[A-Z][A-Z0-9_]*(?=\.|$)", "*", p) for p in parts)
        return any(fnmatch.fnmatchcase(n, pattern) for n in files())
    return relpath in set(files()) or relpath in directories()


def model_equations():
    """The equation numbers docs/model.md defines: `(N)` ending a line of a code block, each
    number once."""
    text = (ROOT / "docs/model.md").read_text(encoding="utf-8")
    numbers = []
    for _, line, fenced in prose_lines(text):
        indented = line.startswith("    ") and line.strip()
        if (fenced or indented) and not FENCE.match(line):
            m = EQUATION_LABEL.search(line)
            if m:
                numbers.append(int(m.group(1)))
    return numbers


class NothingOutsideTheRepository(unittest.TestCase):
    def test_no_file_cites_a_note_kept_outside_the_repository(self):
        found = []
        for name in files():
            data = (ROOT / name).read_bytes()
            for needle in OUTSIDE:
                if needle.encode() in data:
                    line = data[:data.index(needle.encode())].count(b"\n") + 1
                    found.append(f"{name}:{line}: {needle}")
        self.assertEqual(found, [], "files naming notes outside the repository")


class LinksAndPaths(unittest.TestCase):
    def test_every_relative_markdown_link_resolves(self):
        broken = []
        for page in markdown_files():
            base = Path(page).parent
            text = (ROOT / page).read_text(encoding="utf-8")
            for number, line, fenced in prose_lines(text):
                if fenced:
                    continue
                for m in LINK.finditer(INLINE_CODE.sub("", line)):
                    target = m.group(1)
                    if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target):  # http:, mailto:, ...
                        continue
                    path, _, anchor = target.partition("#")
                    if path:
                        rel = (base / path).as_posix() if not path.startswith("/") else path.lstrip("/")
                        rel = self.normalise(rel)
                        if rel is None or not resolves(rel):
                            broken.append(f"{page}:{number}: {target}: no such file")
                            continue
                    else:
                        rel = page
                    if anchor and rel.endswith(".md") and anchor not in anchors(rel):
                        broken.append(f"{page}:{number}: {target}: no heading #{anchor} in {rel}")
        self.assertEqual(broken, [])

    def test_every_path_the_documentation_names_exists(self):
        missing = []
        for page in doc_pages():
            text = (ROOT / page).read_text(encoding="utf-8")
            for number, line, _ in prose_lines(text):
                for m in NAMED_PATH.finditer(line):
                    path = m.group(1).rstrip(".,;:")
                    if not resolves(path):
                        missing.append(f"{page}:{number}: {path}")
        self.assertEqual(missing, [])

    @staticmethod
    def normalise(rel):
        parts = []
        for p in rel.split("/"):
            if p in ("", "."):
                continue
            if p == "..":
                if not parts:
                    return None  # outside the repository
                parts.pop()
            else:
                parts.append(p)
        return "/".join(parts)


class ModelCitations(unittest.TestCase):
    def test_docs_model_numbers_its_equations_once_each_from_1(self):
        numbers = model_equations()
        self.assertEqual(len(numbers), len(set(numbers)), f"an equation number defined twice: {numbers}")
        self.assertEqual(sorted(numbers), list(range(1, max(numbers) + 1)), "equation numbers with a gap")

    def test_every_cited_equation_is_one_docs_model_defines(self):
        defined = set(model_equations())
        bad = []
        for name in files():
            try:
                text = (ROOT / name).read_text(encoding="utf-8")
            except UnicodeDecodeError:
                continue  # binary
            for number, line in enumerate(text.splitlines(), 1):
                at = line.find("docs/model.md")
                if at < 0:
                    continue
                for m in EQ_CITE.finditer(line, at):
                    lo = int(m.group(1))
                    hi = int(m.group(2)) if m.group(2) else lo
                    for n in range(lo, hi + 1):
                        if n not in defined:
                            bad.append(f"{name}:{number}: eq. {n}")
        self.assertEqual(bad, [])

    def test_every_cited_section_is_a_heading_of_its_page(self):
        bad = []
        cache = {}
        for name in files():
            try:
                text = (ROOT / name).read_text(encoding="utf-8")
            except UnicodeDecodeError:
                continue
            for number, line in enumerate(text.splitlines(), 1):
                for m in SECTION_CITE.finditer(line):
                    page = m.group(1)
                    if page not in cache:
                        cache[page] = [h.lower() for h in headings(page)] if (ROOT / page).is_file() else None
                    if cache[page] is None:
                        bad.append(f"{name}:{number}: {page}: no such page")
                        continue
                    for cited in re.findall(r"\"([^\"\n]+)\"", m.group(2)):
                        c = cited.lower()
                        if not any(h == c or (h.startswith(c) and not h[len(c)].isalnum()) for h in cache[page]):
                            bad.append(f"{name}:{number}: {page} has no section \"{cited}\"")
        self.assertEqual(bad, [])


if __name__ == "__main__":
    unittest.main()
