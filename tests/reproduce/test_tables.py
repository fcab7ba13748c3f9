"""tables.md cells: "ours [Wilson 95 %] / paper" for the rows a recipe claims, "—" for rows
and tasks not run, and rows of their own for methods the paper does not have."""

from insertbench.harness.summary import wilson_interval
from insertbench.reproduce.tables import render_tables

PLUG, USBC = "InsertBench/Plug-v1", "InsertBench/USBC-v1"


def _doc(method, cells):
    summary = [{"env_id": t, "split": s, "episodes": n, "successes": k, "success_rate": k / n,
                "ci95": list(wilson_interval(k, n))} for (t, s), (k, n) in cells.items()]
    return {"summary": summary, "episodes": [None] * sum(n for _, n in cells.values()),
            "policy": {"target": f"pkg:{method}", "checkpoint_sha256": "ab" * 32}}


def _manifest(recipes):
    profile = {"name": "quick", "custom": False, "note": "a note", "episodes": 20, "demos": 10,
               "tasks": [PLUG, USBC], "max_steps": None}
    return {"profile": profile, "recipes": {m: {"paper_rows": rows} for m, rows in recipes.items()}}


def test_cells_pair_ours_with_the_papers():
    docs = {"posedp": [_doc("posedp", {(PLUG, "id"): (17, 20), (USBC, "id"): (3, 20), (PLUG, "ood"): (20, 20),
                                       (USBC, "ood"): (0, 20)})],
            "sb3": [_doc("sb3", {(PLUG, "id"): (1, 20), (USBC, "id"): (0, 20)})]}
    text = render_tables(docs, _manifest({"posedp": {"I": "PoseDP", "II": "PoseDP", "III": "PoseDP w/ DPE"},
                                          "sb3": {}}))
    lo, hi = wilson_interval(17, 20)
    pooled = wilson_interval(20, 40)
    assert (f"| PoseDP (`posedp`) | 85 [{100 * lo:.0f}, {100 * hi:.0f}] / 100 | — / 100 | — / 90 | — / 100 | — / 70 | "
            f"15 [5, 36] / 30 | 50 [{100 * pooled[0]:.0f}, {100 * pooled[1]:.0f}] / 81.7 |") in text
    assert "| PoseDP (`posedp`) | 100 [84, 100] / 90 |" in text  # Table II, ood
    assert "| PoseDP w/ DPE (`posedp`) | 85 [" in text  # Table III
    assert "| PoseDP w/ DPE (not run) | — / 90 |" in text  # Table IV: not claimed by the recipe
    assert "| RPDP (not run) | — / 100 | — / 100 | — / 90 | — / 90 | — / 70 | — / 100 | — / 91.7 |" in text
    assert "| `sb3` (not in the paper) | 5 [" in text and text.count("`sb3` (not in the paper)") == 2  # I and II
    assert "| `sb3` (not in the paper) | — / — |" in text  # no ood run: ours and the paper's both empty
    assert ("**Not the protocol:** with 20 episodes per cell the intervals are wide; other training steps than "
            "the full recipes'") in text  # a quick run says its intervals are wide and its numbers low


def test_the_header_gives_each_methods_demonstration_count():
    docs = {m: [_doc(m, {(PLUG, "id"): (1, 20)})] for m in ("posedp", "act", "rise")}
    manifest = {**_manifest({"posedp": {"I": "PoseDP"}, "act": {"I": "ACT"}, "rise": {"I": "RISE"}}),
                "demos": {"posedp": 10, "act": 50, "rise": 50}}
    assert "episodes per task and split, 10 demonstrations per task (act, rise: 50), tasks" in render_tables(docs, manifest)
    manifest["demos"] = {"act": 50, "rise": 50}
    assert ", 50 demonstrations per task, tasks" in render_tables(docs, manifest)
    del manifest["demos"]  # a reproduction from before per-method counts: the profile's
    assert ", 10 demonstrations per task, tasks" in render_tables(docs, manifest)


def test_a_methods_training_seeds_pool_per_cell():
    seeds = [_doc("posedp", {(PLUG, "id"): (k, 50), (USBC, "id"): (j, 50)}) for k, j in ((40, 2), (30, 5), (50, 0))]
    manifest = _manifest({"posedp": {"I": "PoseDP"}})
    manifest["profile"].update(name="full", episodes=50, seeds=[0, 1, 2])
    text = render_tables({"posedp": seeds}, manifest)
    plug, usbc, both = wilson_interval(120, 150), wilson_interval(7, 150), wilson_interval(127, 300)
    assert (f"| PoseDP (`posedp`) | 80 [{100 * plug[0]:.0f}, {100 * plug[1]:.0f}] / 100 | — / 100 | — / 90 | "
            f"— / 100 | — / 70 | 5 [{100 * usbc[0]:.0f}, {100 * usbc[1]:.0f}] / 30 | "
            f"42 [{100 * both[0]:.0f}, {100 * both[1]:.0f}] / 81.7 |") in text
    assert "3 training seeds (0, 1, 2) x 50 episodes per task and split, pooled (150 per cell)" in text
    assert "Not the protocol" not in text  # 150 pooled episodes per cell, the full recipes
    assert "| `posedp` | 2 | `results/posedp-seed2.json` | 100 |" in text
    manifest["profile"]["seeds"] = [0]  # one seed of 50: too few episodes
    assert "**Not the protocol:** with 50 episodes per cell the intervals are wide." in \
        render_tables({"posedp": seeds[:1]}, manifest)
