"""The README's table of the paper's claims tested at matched phi is comparison.md's, row for
row: its numbers come from the datasets through the compare step, never typed in (after a
rerun, copy the section's rows into the README)."""

from __future__ import annotations

from itertools import takewhile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SECTION = "## The paper's claims as tests at matched phi"
HEADER = "| claim | test (a / b at matched phi) | result | verdict |"


def _table_after(text: str, header: str) -> list[str]:
    """The rows of the Markdown table that starts with `header`."""
    lines = text.split(header, 1)[1].splitlines()[2:]
    return list(takewhile(lambda line: line.startswith("|"), lines))


def test_the_readme_quotes_the_claims_as_comparison_md_tests_them():
    comparison = (REPO / "results" / "tables" / "comparison.md").read_text()
    readme = (REPO / "README.md").read_text()
    assert SECTION in comparison and HEADER in readme
    tested = _table_after(comparison.split(SECTION, 1)[1], HEADER)
    quoted = _table_after(readme, HEADER)
    assert tested, "comparison.md tests no claim"
    assert quoted == tested, ("README.md's claims table differs from comparison.md's: copy "
                              f"the rows of its section {SECTION!r}")
    for claim in ("insensitive", "coincides"):
        assert any(claim in row.split("|")[1] for row in quoted)
