#!/usr/bin/python3
"""Every citation of the project's documents points at something that exists.

Scans every file git knows (tracked, plus untracked files that are not ignored, so a new
file counts before it is added), except the benchmark data docs/bench/*.json and binary
files, and checks:

  paths     every path under docs/ named in the text exists (trailing punctuation,
            backticks, quotes and parentheses stripped; a directory counts);
  names     every bare document name such as math.md or design.md names a file of the
            repository (under docs/, at the root, or anywhere else it is tracked);
  sections  every "math.md section N", "math.md sections N and M", "math.md §N" (also
            split over two comment lines, or with backticks or a comma between) names a
            top-level heading "## N." of docs/math.md, and N.M a heading "### N.M"; a bare
            "§N" counts as a math.md section when math.md is named earlier in the same
            paragraph;
  self      inside docs/*.md, "section N" / "section N.M" without a document name refers to
            the document's own numbered headings;
  headings  a document name followed by one or more quoted headings, e.g. processes.md
            and then the quoted name of one of its headings, names headings that exist in
            that document.

Failures list file:line, what kind of citation it is and the missing target. Standard
library only; run from anywhere:

  /usr/bin/python3 tests/docs_citations_test.py
"""

import bisect
import os
import re
import subprocess
import sys
import unittest
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

# Leading comment markers removed before lines are joined, so a citation broken over two
# comment lines ("... docs/math.md" / "// section 3 ...") reads as one phrase.
COMMENT_LEADER = re.compile(r"^\s*(?:/{2,}!?|#+|/\*+|\*+|--|;+)?\s?")

# A path under docs/, not part of a longer path (../docs/, https://x/docs/, foo_docs/).
DOCS_PATH = re.compile(r"(?<![\w.\-/])docs/[A-Za-z0-9_./\-]*")
# A bare document name: not preceded by a path or a word character.
BARE_DOC = re.compile(r"(?<![\w.\-/\\])([A-Za-z0-9_\-]+\.md)\b")
# math.md, optional closing backtick/quote, optional comma or parenthesis, then
# section(s)/§ and one or more numbers (N or N.M) joined by commas, "and" or "or".
NUMBER = r"\d+(?:\.\d+)*"
MATH_SECTION = re.compile(
    r"math\.md[`'\"]*\s*[,(]?\s*(?:sections?\s*|§\s*)"
    r"(?P<nums>" + NUMBER + r"(?:\s*(?:,|and|or|&)\s*(?:§\s*)?" + NUMBER + r")*)")
BARE_SECTION_SIGN = re.compile(r"§\s*(" + NUMBER + r")")
SELF_SECTION = re.compile(
    r"\bsections?\s+(?P<nums>" + NUMBER + r"(?:\s*(?:,|and|or|&)\s*" + NUMBER + r")*)")
# A document name, then quoted heading names (a heading starts with a capital letter): the
# name and a comma, a colon or an opening parenthesis, then one or more quoted headings.
# A name directly followed by a double quote is the end of a string literal, not a citation.
HEADING_TEXT = r"\"[A-Z][^\"\n{}=;]{0,79}\""
QUOTED_HEADINGS = re.compile(
    r"(?<![\w.\-])(?:docs/)?(?P<doc>[A-Za-z0-9_\-]+\.md)(?!\")[`']*\s*[,(:]?\s*"
    r"(?P<quotes>" + HEADING_TEXT + r"(?:\s*(?:,|and)\s*" + HEADING_TEXT + r")*)")
QUOTED = re.compile(r"\"([^\"\n]+)\"")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
HEADING_NUMBER = re.compile(r"^(" + NUMBER + r")\.?(?:\s|$)")
FENCE = re.compile(r"^\s*(```|~~~)")

TRAILING = ".,;:)]}`'\"!?*"
# A repository source file named in prose or a comment ("agent/control/unicycle3d.h").
SOURCE_PATH = re.compile(
    r"(?<![\w.\-/])(?:agent|leader|coordinator|config|idl|sim|scripts|tests)/"
    r"[A-Za-z0-9_./\-]*\.(?:h|cpp|py|yaml|idl|md|xml|txt|cmake)\b")


def numbers_in(text):
    return re.findall(NUMBER, text)


class Document:
    """Headings of one Markdown document: their texts and section numbers."""

    def __init__(self, text):
        self.titles = set()
        self.numbers = set()
        self.top_numbers = set()  # "## N." headings
        in_fence = False
        for line in text.splitlines():
            if FENCE.match(line):
                in_fence = not in_fence
                continue
            if in_fence:
                continue
            m = HEADING.match(line)
            if not m:
                continue
            level, title = len(m.group(1)), m.group(2).strip()
            self.titles.add(title)
            n = HEADING_NUMBER.match(title)
            if n:
                self.numbers.add(n.group(1))
                self.titles.add(title[n.end():].strip())
                if level == 2 and "." not in n.group(1):
                    self.top_numbers.add(n.group(1))

    def has_section(self, number):
        if "." in number:
            return number in self.numbers
        return number in self.top_numbers

    def has_heading(self, title):
        return title.strip() in self.titles


class Joined:
    """A file's lines with comment leaders stripped, joined by spaces; blank lines become
    paragraph breaks ("\\n"). Maps offsets back to 1-based line numbers."""

    def __init__(self, text):
        parts, self.starts, self.lines = [], [], []
        offset = 0
        for number, raw in enumerate(text.splitlines(), start=1):
            line = COMMENT_LEADER.sub("", raw, count=1).rstrip()
            if not line.strip():
                parts.append("\n")
                offset += 1
                continue
            self.starts.append(offset)
            self.lines.append(number)
            parts.append(line + " ")
            offset += len(line) + 1
        self.text = "".join(parts)

    def line_of(self, offset):
        i = bisect.bisect_right(self.starts, offset) - 1
        return self.lines[max(i, 0)] if self.lines else 1


class Scanner:
    """Finds broken citations in texts, given the repository's documents and files."""

    def __init__(self, documents, existing_paths, basenames):
        self.documents = documents          # "docs/math.md" -> Document
        self.existing = existing_paths      # callable: repo-relative path -> bool
        self.basenames = basenames          # set of file names anywhere in the repo

    @staticmethod
    def check_sources(rel):
        """Source paths are checked everywhere but in tests, whose fixtures name made-up
        files on purpose."""
        return not rel.startswith("tests/") and "/test_" not in rel

    def document(self, name):
        for key in ("docs/" + name, name):
            if key in self.documents:
                return self.documents[key]
        return None

    def scan(self, rel, text):
        """Problems in `text` (the file `rel`) as (line, kind, target) tuples."""
        problems = []
        raw_lines = text.splitlines()
        for number, line in enumerate(raw_lines, start=1):
            for m in DOCS_PATH.finditer(line):
                path = m.group(0).rstrip(TRAILING)
                if path.rstrip("/") in ("docs", "") or self.existing(path.rstrip("/")):
                    continue
                problems.append((number, "path", path))
            if self.check_sources(rel):
                for m in SOURCE_PATH.finditer(line):
                    if not self.existing(m.group(0)):
                        problems.append((number, "source", m.group(0)))
            for m in BARE_DOC.finditer(line):
                name = m.group(1)
                if self.document(name) is None and name not in self.basenames:
                    problems.append((number, "document", name))

        joined = Joined(text)
        consumed = []
        math = self.document("math.md")
        for m in MATH_SECTION.finditer(joined.text):
            consumed.append((m.start(), m.end()))
            for n in numbers_in(m.group("nums")):
                if math is None or not math.has_section(n):
                    problems.append((joined.line_of(m.start()), "math.md section", n))
        for paragraph_start, paragraph in self._paragraphs(joined.text):
            for m in BARE_SECTION_SIGN.finditer(paragraph):
                start = paragraph_start + m.start()
                if any(a <= start < b for a, b in consumed):
                    continue
                if "math.md" not in paragraph[:m.start()]:
                    continue  # no document named: not ours to judge
                n = m.group(1)
                if math is None or not math.has_section(n):
                    problems.append((joined.line_of(start), "math.md section", n))

        own = self.documents.get(rel) if rel.startswith("docs/") else None
        if own is not None:
            for m in SELF_SECTION.finditer(joined.text):
                if any(a <= m.start() < b for a, b in consumed):
                    continue
                before = joined.text[max(0, m.start() - 40):m.start()]
                if re.search(r"\.md[`'\"]*\s*[,(]?\s*$", before):
                    continue  # "<name>.md, section N": another document (checked above)
                for n in numbers_in(m.group("nums")):
                    if not own.has_section(n):
                        problems.append((joined.line_of(m.start()), rel + " section", n))

        for m in QUOTED_HEADINGS.finditer(joined.text):
            doc = self.document(m.group("doc"))
            if doc is None:
                continue  # an unknown document is reported as such above
            for title in QUOTED.findall(m.group("quotes")):
                if not doc.has_heading(title):
                    problems.append((joined.line_of(m.start()), m.group("doc") + " heading",
                                     '"' + title + '"'))
        return sorted(set(problems))

    @staticmethod
    def _paragraphs(text):
        start = 0
        for part in text.split("\n"):
            yield start, part
            start += len(part) + 1


def git_files():
    """Tracked files plus untracked, not ignored ones (repo-relative, existing only)."""
    names = set()
    for args in (["ls-files", "-z"], ["ls-files", "-z", "--others", "--exclude-standard"]):
        out = subprocess.run(["git", "-C", str(REPO)] + args, check=True,
                             capture_output=True).stdout.decode("utf-8", "surrogateescape")
        names.update(n for n in out.split("\0") if n)
    return sorted(n for n in names if (REPO / n).is_file())


def scanned(rel):
    if re.fullmatch(r"docs/bench/[^/]+\.json", rel):
        return False
    return True


def read_text(path):
    """The file's text, or None for a binary file."""
    data = path.read_bytes()
    if b"\0" in data[:8192]:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def repository_scanner(files):
    documents = {}
    for rel in files:
        if rel.endswith(".md"):
            text = read_text(REPO / rel)
            if text is not None:
                documents[rel] = Document(text)
    basenames = {os.path.basename(rel) for rel in files}
    return Scanner(documents, lambda p: (REPO / p).exists(), basenames)


class DocsCitationsTest(unittest.TestCase):
    def test_every_citation_resolves(self):
        files = git_files()
        self.assertIn("docs/math.md", files, "docs/math.md is cited but not in the tree")
        self.assertIn("docs/design.md", files, "docs/design.md is cited but not in the tree")
        scanner = repository_scanner(files)
        problems = []
        for rel in files:
            if not scanned(rel):
                continue
            text = read_text(REPO / rel)
            if text is None:
                continue
            for line, kind, target in scanner.scan(rel, text):
                problems.append(f"{rel}:{line}: {kind}: {target} does not exist")
        self.assertEqual(problems, [], "broken citations:\n  " + "\n  ".join(problems))

    def test_math_md_has_the_sections_the_code_cites(self):
        math = Document((REPO / "docs/math.md").read_text(encoding="utf-8"))
        for n in map(str, range(1, 8)):
            self.assertTrue(math.has_section(n), f"docs/math.md has no '## {n}.' heading")


class ScannerSelfCheck(unittest.TestCase):
    """The scanner can fail: fed a text with broken citations, it reports each one."""

    def setUp(self):
        math = Document("# M\n## 1. One\n### 1.2 Sub\n## 2. Two\n")
        procs = Document("# P\n## Discovery\n## Clocks\n")
        docs = {"docs/math.md": math, "docs/processes.md": procs}
        present = {"docs/math.md", "docs/processes.md", "docs/bench"}
        self.scanner = Scanner(docs, lambda p: p in present, {"math.md", "processes.md"})

    def kinds(self, text, rel="src/fake.cpp"):
        return [(line, kind, target) for line, kind, target in self.scanner.scan(rel, text)]

    def test_reports_a_missing_path_and_a_missing_section(self):
        # Built from pieces so that this file itself cites nothing broken.
        fake = "// see {d}/does-not-exist.md\n// and the {m} {s} 9 for the rest\n".format(
            d="docs", m="math.md", s="section")
        found = self.kinds(fake)
        self.assertIn((1, "path", "docs" + "/does-not-exist.md"), found)
        self.assertIn((2, "math.md section", "9"), found)

    def test_citation_split_over_comment_lines_and_other_spellings(self):
        s = "sec" + "tion"
        fake = ("# the {m}\n# {s} 9 here\n"
                "x (`docs/{m}` \u00a71) y \u00a77\n"
                "z {m} {s}s 1 and 5, {m}, {s} 1.2, {m} {s} 1.3\n").format(m="math.md", s=s)
        found = self.kinds(fake)
        self.assertIn((1, "math.md section", "9"), found)
        self.assertIn((3, "math.md section", "7"), found)  # bare sign after math.md
        self.assertIn((4, "math.md section", "5"), found)
        self.assertIn((4, "math.md section", "1.3"), found)
        self.assertNotIn((3, "math.md section", "1"), found)
        self.assertNotIn((4, "math.md section", "1"), found)
        self.assertNotIn((4, "math.md section", "1.2"), found)
        self.assertEqual(len(found), 4, found)

    def test_reports_a_missing_source_file_outside_tests(self):
        fake = "see agent/" + "control/gone.h and agent/control/here.h\n"
        self.scanner.existing = lambda p: p == "agent/control/here.h"
        self.assertEqual(self.kinds(fake, rel="README.md"),
                         [(1, "source", "agent/" + "control/gone.h")])
        self.assertEqual(self.kinds(fake, rel="tests/fixture_test.cpp"), [])

    def test_good_citations_pass(self):
        fake = ("// docs/math.md section 1, docs/processes.md. (docs/bench/) math.md \u00a72\n"
                "// `docs/processes.md`, \"Discovery\" and processes.md (\"Discovery\", \"Clocks\")\n")
        self.assertEqual(self.kinds(fake), [])

    def test_reports_missing_documents_and_headings(self):
        missing = "nowhere" + ".md"
        fake = 'see {x} and processes.md, "{h}"\n'.format(x=missing, h="Nope")
        found = self.kinds(fake)
        self.assertIn((1, "document", missing), found)
        self.assertIn((1, "processes.md heading", '"Nope"'), found)

    def test_own_sections_of_a_document(self):
        rel = "docs" + "/m.md"
        text = "# M\n## 1. One\nSee section 1 and section 4.\n"
        scanner = Scanner({rel: Document(text)}, lambda p: False, set())
        self.assertEqual(scanner.scan(rel, text), [(3, rel + " section", "4")])


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]] + sys.argv[1:], verbosity=2)
