"""The paper's Tables I-IV as data: checked twice, against the paper's LaTeX source (where
shared/reference is at hand) and, always, each row's average against its six cells."""

import re
from pathlib import Path

import pytest

from insertbench.harness import leaderboard
from insertbench.harness.paper import TABLES, paper_rows, paper_tables, table_split

ROOT = Path(__file__).resolve().parents[2]
TEX_NAME = "reference/pose_guided_insertion_paper.tex"
CANDIDATES = [ROOT / "shared" / TEX_NAME, ROOT.parent / "shared" / TEX_NAME, Path("/work/shared") / TEX_NAME]


def _tex_tables(text: str) -> dict:
    """label -> {row name: values} of every tabular in the source."""
    out = {}
    for block in re.findall(r"\\begin\{table\}(.*?)\\end\{table\}", text, re.S):
        label = re.search(r"\\label\{([^}]*)\}", block).group(1)
        rows = {}
        for line in block.split("\\\\"):
            line = re.sub(r"\\(textbf|cite)\{([^}]*)\}", lambda m: m.group(2) if m.group(1) == "textbf" else "", line)
            line = line.replace("\\hline", "").strip()
            cells = [c.strip() for c in line.split("&")]
            if len(cells) == 8 and all(re.fullmatch(r"[\d.]+", c) for c in cells[1:]) and cells[0] != "Methods":
                rows[cells[0].strip()] = [float(c) for c in cells[1:]]
        out[label] = rows
    return out


def test_the_tables_equal_the_papers_source():
    tex = next((p for p in CANDIDATES if p.is_file()), None)
    if tex is None:
        pytest.skip("the paper's source (shared/reference) is not here")
    source = _tex_tables(tex.read_text())
    for table in TABLES:
        label = paper_tables()["tables"][table]["label"]
        assert {k: list(v) for k, v in paper_rows(table).items()} == source[label], table


@pytest.mark.parametrize("table", TABLES)
def test_every_average_is_its_rows_mean(table):
    for row, values in paper_rows(table).items():
        assert len(values) == 7
        assert round(sum(values[:6]) / 6, 1) == values[6], (table, row)


def test_splits_and_the_leaderboards_copy():
    assert [table_split(t) for t in TABLES] == ["id", "ood", "id", "ood"]
    assert leaderboard.PAPER_RESULTS == {"id": paper_rows("I"), "ood": paper_rows("II")}
    # The paper reports SPOT and its own "PoseDP w/ MLP" apart, with the same averages.
    assert paper_rows("I")["SPOT"][6] == paper_rows("III")["PoseDP w/ MLP"][6] == 71.7
