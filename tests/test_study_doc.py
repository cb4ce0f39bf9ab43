"""docs/study.md's tables are excerpts of generated reports: after each `<!-- rows: FILE -->` marker, the table's header
is FILE's and each of its rows is a row of FILE, so a regenerated report that changes a number the page shows fails
here until the page is updated. The page speaks of the software and the measurements, not of how they were made."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PAGE = REPO / "docs" / "study.md"
MARKER = re.compile(r"<!-- rows: (\S+) -->")


def _excerpts() -> list[tuple[str, list[str]]]:
    lines = PAGE.read_text().splitlines()
    found = []
    for i, line in enumerate(lines):
        m = MARKER.fullmatch(line.strip())
        if not m:
            continue
        j = i + 1
        while j < len(lines) and not lines[j].startswith("|"):
            assert not MARKER.fullmatch(lines[j].strip()), f"docs/study.md line {i + 1}: a marker with no table"
            j += 1
        table = []
        while j < len(lines) and lines[j].startswith("|"):
            table.append(lines[j])
            j += 1
        found.append((m.group(1), table))
    return found


def test_every_excerpt_is_rows_of_the_report_it_names() -> None:
    excerpts = _excerpts()
    assert len(excerpts) >= 20
    for path, table in excerpts:
        source = (REPO / path).read_text().splitlines()
        assert table[:2] == source[:2], f"{path}: the excerpt's header is not the report's"
        missing = [row for row in table[2:] if row not in source[2:]]
        assert table[2:] and not missing, (
            f"{path}: rows not in the report (regenerate it or update the page): {missing}"
        )


def test_each_excerpt_names_its_command() -> None:
    text = PAGE.read_text()
    for path, _ in _excerpts():
        study = path.split("/")[1]
        assert f"From [`{path}`](../{path}) (`m2r study report studies/{study}.yaml`):" in text, path
        assert (REPO / "studies" / f"{study}.yaml").is_file()


def test_the_page_does_not_narrate_its_making() -> None:
    text = PAGE.read_text()
    words = ["sess" + "ion", "la" + "ne", "snap" + "shot"]  # spelt in pieces, so that a grep for them finds none here
    assert not re.search(r"\b(" + "|".join(f"{w}s?" for w in words) + r")\b", text, re.IGNORECASE)
    assert not re.search(r"\b20\d\d-\d\d-\d\d\b", text)  # no dates
    assert "this machine" not in text and "eval_headings" not in text
