"""The background docs: every `docs/<name>.md §N` cited in the code, the recipes, the tests and the
docs names a file and a section that exist, and the docs stand on their own."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
CITATION = re.compile(r"docs/(\w+)\.md((?:[ ,]*§\d+(?:-§\d+)?)*)")
SECTION = re.compile(r"^## §(\d+) ", re.M)
SOURCES = ("behaviours", "drivers", "tests", "trees", "vfgrasp_bt", "docs")


def sections(doc: Path) -> set[int]:
    return {int(n) for n in SECTION.findall(doc.read_text(encoding="utf-8"))}


def cited(text: str) -> list[tuple[str, list[int]]]:
    """(doc name, section numbers) per citation; a range §a-§b names every section in it."""
    out = []
    for name, refs in CITATION.findall(text):
        numbers: list[int] = []
        for a, b in re.findall(r"§(\d+)(?:-§(\d+))?", refs):
            numbers.extend(range(int(a), int(b or a) + 1))
        out.append((name, numbers))
    return out


def test_citations_are_parsed_with_ranges_and_lists():
    assert cited("(docs/hardware.md §1, §2, §5)") == [("hardware", [1, 2, 5])]
    assert cited("docs/method.md §1-§3 and docs/simulation.md.") == [("method", [1, 2, 3]), ("simulation", [])]


def test_every_cited_section_exists():
    docs = {p.stem: sections(p) for p in DOCS.glob("*.md")}
    problems = []
    files = [p for d in SOURCES for p in (ROOT / d).rglob("*") if p.suffix in (".py", ".yaml", ".md")]
    for path in files:
        for name, numbers in cited(path.read_text(encoding="utf-8")):
            if name not in docs:
                problems.append(f"{path.relative_to(ROOT)}: docs/{name}.md does not exist")
                continue
            problems += [f"{path.relative_to(ROOT)}: docs/{name}.md has no §{n}" for n in numbers
                         if n not in docs[name]]
    assert not problems, "\n".join(problems)


def test_the_docs_number_their_sections_in_order_and_cite_nothing_outside():
    for doc in DOCS.glob("*.md"):
        text = doc.read_text(encoding="utf-8")
        numbers = [int(n) for n in SECTION.findall(text)]
        assert numbers == list(range(1, len(numbers) + 1)), (doc.name, numbers)
        assert "shared/" not in text and "reference notes" not in text, doc.name
