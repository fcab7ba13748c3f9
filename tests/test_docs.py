"""The docs say what the code does."""

from pathlib import Path

from insertbench.task_table import task_table_markdown

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_task_table_in_docs_matches_the_taskspecs():
    text = (DOCS / "tasks.md").read_text()
    begin, end = "<!-- task-table:begin -->\n", "<!-- task-table:end -->"
    table = text[text.index(begin) + len(begin):text.index(end)]
    assert table == task_table_markdown()


def test_readme_has_exactly_two_setup_commands():
    readme = (DOCS.parent / "README.md").read_text()
    setup = readme[readme.index("## Set up"):readme.index("## Tasks")]
    commands = [line for line in setup.splitlines() if line.startswith("pip install")]
    assert commands == ['pip install . && insertbench eval --episodes 3',
                        'pip install -e ".[test]" && python -m pytest']
    ci = (DOCS.parent / ".ci" / "run").read_text()
    assert commands[1] in ci  # CI runs the README's test command


def test_harness_doc_lists_every_eval_option_and_reference_policy():
    import argparse
    import re

    from entry_point_helpers import declared_policy_entry_points
    from insertbench.harness import cli
    from insertbench.harness.episode import FAILURE_CLASSES
    from insertbench.harness.seeds import PUBLIC_BASE

    text = (DOCS / "harness.md").read_text()
    sub = argparse.ArgumentParser().add_subparsers()
    cli.add_parsers(sub)
    sections = {"eval": text[text.index("## Running an evaluation"):text.index("## Seeds")],
                "leaderboard": text[text.index("## The leaderboard"):]}
    for command, section in sections.items():
        options = {o for a in sub.choices[command]._actions for o in a.option_strings if o.startswith("--")}
        documented = set(re.findall(r"^\| `(--[a-z-]+)` \|", section, flags=re.M))
        assert documented == options - {"--help", "--quiet"}, command
    policies = set(re.findall(r"^\| `([a-z-]+)` \| (?:yes|no) \|", text, flags=re.M))
    # The learned ones: docs/policies.md, rl.md.
    assert policies == set(declared_policy_entry_points()) - {"posedp", "spot", "rpdp", "rpdp-cat", "act", "rise", "sb3"}
    for split, base in PUBLIC_BASE.items():
        assert f"{split}: {base:,}".replace(",", " ") in text.replace("\n  ", " ")
    for cls in FAILURE_CLASSES:
        assert f"`{cls}`" in text


def test_readme_lists_every_benchmark_script():
    readme = (DOCS.parent / "README.md").read_text()
    table = readme[readme.index("## Benchmarks"):]
    scripts = [p.name for p in sorted((DOCS.parent / "benchmarks").glob("*.py"))
               if 'if __name__ == "__main__":' in p.read_text()]  # map_cells.py is their library
    assert len(scripts) >= 10
    assert [s for s in scripts if f"| `benchmarks/{s}` |" not in table] == []
