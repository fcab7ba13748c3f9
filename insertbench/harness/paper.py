"""The paper's success-rate tables (Sun et al., Tables I-IV), as data: ``paper_tables.json``
beside this module, copied from the paper's LaTeX source (tests/harness/test_paper.py checks
the copy against the source where it is at hand, and every average against its row).

Each table has the split it was measured on (``id``: Tables I, III; ``ood``: II, IV) and
rows of seven numbers: success % over 10 real-robot trials on tasks 1-6 (the order of
``insertbench.tasks.registered_ids()``: Plug ... USB-C) and the paper's average.
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources

TABLES = ("I", "II", "III", "IV")


@lru_cache(maxsize=1)
def paper_tables() -> dict:
    """The whole document: ``source``, ``trials_per_cell``, ``columns`` and ``tables``."""
    return json.loads(resources.files("insertbench.harness").joinpath("paper_tables.json").read_text())


def paper_rows(table: str) -> dict[str, tuple[float, ...]]:
    """Row name -> its seven numbers, for table ``I`` ... ``IV``."""
    tables = paper_tables()["tables"]
    if table not in tables:
        raise ValueError(f"the paper has tables {', '.join(TABLES)}, not {table!r}")
    return {name: tuple(values) for name, values in tables[table]["rows"].items()}


def table_split(table: str) -> str:
    return paper_tables()["tables"][table]["split"]
