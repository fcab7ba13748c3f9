"""Does a policy search, and does it find the contact region? The search measures of
results files (insertbench.harness.search_metrics: first contact, the tip's offset from the
hole axis there, its path and lateral excursion after it, and the time from it to the
end), per method (the results' policy id), task and split: median [interquartile range]
over the episodes whose part touched the target, as a Markdown table.

    python benchmarks/search_metrics.py leaderboard/results            # every *.json in it
    python benchmarks/search_metrics.py posedp.json act.json rise.json --outcome failure

Files written before the measures were recorded count their episodes as not recorded.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from insertbench.harness.results import load
from insertbench.harness.search_metrics import summarise

COLUMNS = (("contact_offset_mm", "offset at contact (mm)", 2), ("search_path_mm", "path after contact (mm)", 1),
           ("search_excursion_mm", "lateral excursion (mm)", 2), ("contact_to_end_s", "contact to end (s)", 1))
OUTCOMES = {"all": lambda e: True, "success": lambda e: e["success"], "failure": lambda e: not e["success"]}


def result_files(paths: list[str]) -> list[Path]:
    files = []
    for p in map(Path, paths):
        if p.is_dir():
            files += sorted(p.glob("*.json"))
        elif p.is_file():
            files.append(p)
        else:
            raise SystemExit(f"no such file or folder: {p}")
    return files


def _cell(q: dict, digits: int) -> str:
    if q["n"] == 0:
        return "—"
    return f"{q['median']:.{digits}f} [{q['q1']:.{digits}f}, {q['q3']:.{digits}f}]"


def table(docs: list[dict], outcome: str = "all") -> str:
    keep = OUTCOMES[outcome]
    lines = ["| method | task | split | episodes | measured | touched | "
             + " | ".join(title for _, title, _ in COLUMNS) + " |",
             "|---|---|---|---|---|---|" + "---|" * len(COLUMNS)]
    for doc in docs:
        for row in summarise([e for e in doc["episodes"] if keep(e)]):
            task = row["env_id"].removeprefix("InsertBench/")
            lines.append(f"| {doc['policy']['id']} | {task} | {row['split']} | {row['episodes']} | {row['recorded']} | "
                         f"{row['touched']} | " + " | ".join(_cell(row[f], d) for f, _, d in COLUMNS) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("paths", nargs="+", help="results files, or folders of them")
    parser.add_argument("--outcome", choices=sorted(OUTCOMES), default="all", help="which episodes to summarise")
    args = parser.parse_args()
    docs = [load(p) for p in result_files(args.paths)]
    print(f"Search measures, {args.outcome} episodes: median [25th, 75th percentile] over the episodes that touched "
          "the target.\n")
    print(table(docs, args.outcome))


if __name__ == "__main__":
    main()
