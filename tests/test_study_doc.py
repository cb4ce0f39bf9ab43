"""The results tables of docs/study.md, docs/pretrain.md and docs/rl-tuning.md are excerpts of generated reports:
after each `<!-- rows: FILE -->` marker, the table's header is FILE's and each of its rows is a row of FILE, so a
regenerated report that changes a number a page shows fails here until the page is updated. docs/study.md speaks
of the software and the measurements, not of how they were made."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PAGE = REPO / "docs" / "study.md"
# each page with generated tables, and how many excerpts it has at least
PAGES = {"study.md": 20, "pretrain.md": 2, "rl-tuning.md": 2}
MARKER = re.compile(r"<!-- rows: (\S+) -->")


def _excerpts(page: Path = PAGE) -> list[tuple[str, list[str]]]:
    lines = page.read_text().splitlines()
    found = []
    for i, line in enumerate(lines):
        m = MARKER.fullmatch(line.strip())
        if not m:
            continue
        j = i + 1
        while j < len(lines) and not lines[j].startswith("|"):
            assert not MARKER.fullmatch(lines[j].strip()), f"{page.name} line {i + 1}: a marker with no table"
            j += 1
        table = []
        while j < len(lines) and lines[j].startswith("|"):
            table.append(lines[j])
            j += 1
        found.append((m.group(1), table))
    return found


@pytest.mark.parametrize("name", PAGES)
def test_every_excerpt_is_rows_of_the_report_it_names(name: str) -> None:
    excerpts = _excerpts(REPO / "docs" / name)
    assert len(excerpts) >= PAGES[name]
    for path, table in excerpts:
        source = (REPO / path).read_text().splitlines()
        headers = [i for i in range(len(source) - 1) if source[i : i + 2] == table[:2]]
        assert headers, f"{path}: the excerpt's header is not one of the report's tables"
        rows = source[headers[0] + 2 :]
        rows = rows[: next((i for i, r in enumerate(rows) if not r.startswith("|")), len(rows))]  # that table's
        missing = [row for row in table[2:] if row not in rows]
        assert table[2:] and not missing, (
            f"{path}: rows not in the report (regenerate it or update the page): {missing}"
        )


@pytest.mark.parametrize("name", PAGES)
def test_each_excerpt_names_its_command(name: str) -> None:
    text = (REPO / "docs" / name).read_text()
    for path, _ in _excerpts(REPO / "docs" / name):
        study = path.split("/")[1]
        assert f"From [`{path}`](../{path}) (`m2r study report studies/{study}.yaml`):" in text, path
        assert (REPO / "studies" / f"{study}.yaml").is_file()


def test_the_page_does_not_narrate_its_making() -> None:
    text = PAGE.read_text()
    words = ["sess" + "ion", "la" + "ne", "snap" + "shot"]  # spelt in pieces, so that a grep for them finds none here
    assert not re.search(r"\b(" + "|".join(f"{w}s?" for w in words) + r")\b", text, re.IGNORECASE)
    assert not re.search(r"\b20\d\d-\d\d-\d\d\b", text)  # no dates
    assert "this machine" not in text and "eval_headings" not in text
