"""The README's results table is the one `m2r study report studies/paper.yaml` generates, so the two cannot drift."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_the_readme_table_is_the_generated_summary() -> None:
    readme = (REPO / "README.md").read_text()
    start, end = readme.index("<!-- summary: generated"), readme.index("<!-- summary:end -->")
    section = readme[start:end]
    generated = (REPO / "studies" / "paper" / "report" / "summary.md").read_text()
    table = "\n".join(line for line in section.splitlines() if line.startswith("|")) + "\n"
    assert table == generated, "README.md's table differs from studies/paper/report/summary.md: copy it over"
    assert "(studies/paper/report/summary.png)" in section and (REPO / "studies/paper/report/summary.png").is_file()


def test_the_readme_starts_with_the_two_commands_and_stays_short() -> None:
    readme = (REPO / "README.md").read_text()
    lines = readme.splitlines()
    assert "    pip install . && m2r quickstart" in lines[:15]
    assert '    pip install -e ".[test]" && pytest -q' in lines[:20]
    assert len(lines) < 200
    ci = (REPO / ".ci" / "run").read_text()
    assert 'pip install -e ".[test]" && pytest -q' in ci
