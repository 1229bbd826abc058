"""No doc drift: every README section and docs/architecture.md § that the code, configs, tests,
benchmarks, cards and docs cite exists, and every in-page link of the README resolves.

Citations take these forms: ``README, "Section"``, ``README section "Section"``, ``README "Section"``,
``README's "Section"`` (a heading of any level in README.md, its text up to any trailing punctuation),
and ``§N`` / ``§N.M`` (docs/architecture.md's ``## N. ...`` / ``### N.M ...`` headings and ``**N.M ...**``
paragraphs).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ("lcdicd_zoo", "conf", "tests", "benchmarks", "baselines", "docs")
SUFFIXES = {".py", ".yaml", ".yml", ".md", ".toml"}
README_CITE = re.compile(r"""README(?:'s)?(?:,| section)? "([^"]+)\"""")
SECTION_CITE = re.compile(r"§ ?(\d+(?:\.\d+)?)")


def _files() -> list[Path]:
    found = [ROOT / "README.md", ROOT / "pyproject.toml"]
    for top in SOURCES:
        found += [p for p in sorted((ROOT / top).rglob("*")) if p.suffix in SUFFIXES and p.is_file()]
    return [p for p in found if p != Path(__file__).resolve()]  # this file's examples cite nothing


def readme_headings(text: str) -> set[str]:
    """The README's section titles, outside fenced code blocks."""
    headings, fenced = set(), False
    for line in text.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and (m := re.match(r"#{1,6} (.+)", line)):
            headings.add(m.group(1).strip())
    return headings


def architecture_sections(text: str) -> set[str]:
    """docs/architecture.md's numbers: ``## 6. The algorithms`` gives "6", ``**6.5 Fusion**`` and
    ``### 9.1 The written-output contract`` "6.5" and "9.1"."""
    top = re.findall(r"^## (\d+)\. ", text, flags=re.M)
    sub = re.findall(r"^(?:\*\*|### )(\d+\.\d+) ", text, flags=re.M)
    return set(top) | set(sub)


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    kept = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return kept.replace(" ", "-")


def test_the_parsers_on_hand_made_text() -> None:
    """Hand-worked: two headings (one fenced away), two § numbers, GitHub slugs."""
    assert readme_headings("# A\n```\n# not\n```\n### B c\n") == {"A", "B c"}
    text = "## 6. Algo\n**6.5 Fusion** text\n## 10. Export\n### 10.1 Files\n"
    assert architecture_sections(text) == {"6", "6.5", "10", "10.1"}
    assert (
        slug("Walkthrough: convert → summary → eval → predict")
        == "walkthrough-convert--summary--eval--predict"
    )
    assert slug("Table A: the AE baseline over k and variant") == "table-a-the-ae-baseline-over-k-and-variant"
    assert README_CITE.findall('(README, "Table A"); README section "Benchmark format v1"') == [
        "Table A",
        "Benchmark format v1",
    ]


def test_every_cited_readme_section_and_architecture_section_exists() -> None:
    headings = readme_headings((ROOT / "README.md").read_text(encoding="utf-8"))
    sections = architecture_sections((ROOT / "docs" / "architecture.md").read_text(encoding="utf-8"))
    missing = []
    for path in _files():
        text = path.read_text(encoding="utf-8")
        where = path.relative_to(ROOT)
        for cited in README_CITE.findall(text):
            # a citation names a heading or its leading words ("Table A" for "Table A: the AE ...")
            if not any(h == cited or h.startswith(cited + ":") for h in headings):
                missing.append(f'{where}: README, "{cited}"')
        for number in SECTION_CITE.findall(text):
            if number not in sections:
                missing.append(f"{where}: docs/architecture.md §{number}")
    assert not missing, "cited but not there:\n" + "\n".join(sorted(set(missing)))


def test_every_in_page_link_of_the_readme_resolves() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    anchors = {slug(h) for h in readme_headings(text)}
    broken = sorted({a for a in re.findall(r"\]\(#([^)]+)\)", text) if a not in anchors})
    assert not broken, f"README links to missing sections: {broken}"
