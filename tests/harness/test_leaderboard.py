"""The leaderboard accepts consistent results files, rejects inconsistent ones with the
reason, marks stale, privileged and verified rows, and renders the paper's tables."""

import json
from pathlib import Path

import pytest

import insertbench
from insertbench.cli import main
from insertbench.harness import leaderboard, results
from insertbench.harness.seeds import episode_seeds, salt_digest
from insertbench.tasks import registered_ids

N = 5  # episodes per cell in these files (the real leaderboard needs 100)
TASKS = list(registered_ids())
REFERENCE_TARGETS = {"scripted": "insertbench.harness.reference:scripted",
                     "blind-push": "insertbench.harness.reference:blind_push"}


@pytest.fixture(scope="module")
def fingerprints():
    return results.task_fingerprints(TASKS)


def make_doc(fingerprints, policy_id="method-a", tasks=TASKS, splits=("id", "ood"), successes=N, privileged=False,
             salt=None, training=None, n=N):
    """A results document as `insertbench eval` writes it, with made-up outcomes:
    ``successes`` of every ``n`` episodes succeed; ``training``: the policy's
    training record (its seed under "seed")."""
    target = REFERENCE_TARGETS.get(policy_id, "pkg.mod:make")
    policy = {"id": policy_id, "target": target, "source": "import path", "privileged": privileged,
              "observations": ["rel_pose"], "obs_mode": "pose", "checkpoint": None, "checkpoint_sha256": None,
              "kwargs": {}, "training": training}
    if training is not None:  # one checkpoint per training seed
        policy.update(checkpoint=f"ckpt_s{training['seed']}", checkpoint_sha256=f"{training['seed']:064x}")
    settings = {"tasks": list(tasks), "splits": list(splits), "episodes": n, "workers": 2, "step_timeout_s": 30.0,
                "max_steps": None}
    seeds = {"mode": "salted" if salt else "public", "salt_sha256": salt_digest(salt) if salt else None}
    header = results.build_header(policy=policy, seeds=seeds, settings=settings,
                                  tasks={t: fingerprints[t] for t in tasks})
    episodes = []
    for t in tasks:
        for s in splits:
            for i in range(n):
                ok = i < successes
                sd = episode_seeds(s, i, salt)
                episodes.append({"env_id": t, "split": s, "index": i, "seed": sd.env_seed,
                                 "policy_seed": sd.policy_seed,
                                 "success": ok, "failure_class": None if ok else "jam", "failure_message": None,
                                 "steps": 300, "sim_time_s": 10.0, "success_time_s": 10.0 if ok else None,
                                 "final_depth_mm": 14.5 if ok else 3.0, "lateral_error_mm": 0.01,
                                 "max_penetration_um": 0.4, "max_wall_penetration_um": 0.2, "grasp_slip_mm": 0.01,
                                 "grasp_slip_deg": 0.02, "physics_valid": True, "n_projected": 0, "wall_s": 2.0,
                                 "policy_s": 0.1})
    return json.loads(json.dumps(results.finalise(header, episodes)))  # as read from a file: nothing shared


def _check(doc, fingerprints, salt=None):
    current = {"insertbench_version": insertbench.__version__, "mujoco": doc["software"]["mujoco"],
               "tasks": fingerprints}
    return leaderboard.check(doc, Path("x.json"), current, required_episodes=N, salt=salt)


def test_a_consistent_file_is_accepted(fingerprints):
    v = _check(make_doc(fingerprints), fingerprints)
    assert (v.status, v.reasons, v.verified) == ("ok", [], False)


def _tamper_summary(d):
    d["summary"][0]["successes"] -= 1


def _foreign_seed(d):
    d["episodes"][3]["seed"] += 1


def _drop_episode(d):
    d["episodes"].pop()
    d["summary"] = results.summarise(d["episodes"], d["settings"]["tasks"], d["settings"]["splits"])


def _cut_short(d):
    d["settings"]["max_steps"] = 100


def _fewer_episodes(d):
    d["settings"]["episodes"] = N - 1


def _break_schema(d):
    del d["episodes"][0]["seed"]


def _invalid_success(d):
    d["episodes"][0]["physics_valid"] = False


def _success_before_the_hold(d):
    d["episodes"][0]["success_time_s"] = 0.2  # the part must stay seated for 0.5 s


def _success_after_the_end(d):
    d["episodes"][0]["success_time_s"] = 12.0


def _edit_clearance(d):
    d["tasks"]["InsertBench/MetalPart-0.01mm-v1"]["clearance_mm"] = 0.28


def _unprivileged_expert(d):
    d["policy"].update(id="scripted", target="insertbench.harness.reference:scripted", privileged=False)


def _privileged_push(d):
    d["policy"].update(id="blind-push", target="insertbench.harness.reference:blind_push", privileged=True)


def _reference_name_on_another_factory(d):
    d["policy"]["id"] = "scripted"


def _privileged_pose_servo(d):  # the non-privileged reference, claimed with the truth
    d["policy"].update(id="pose-servo", target="insertbench.harness.reference:pose_servo", privileged=True)


def _pose_servo_name_on_another_factory(d):
    d["policy"]["id"] = "pose-servo"


@pytest.mark.parametrize("tamper,reason", [
    (_tamper_summary, "summary disagrees with its episodes: summary[0].successes"),
    (_foreign_seed, "foreign seeds: 1 episodes are not on the public seed list"),
    (_drop_episode, "episode counts: InsertBench/USBC-v1 / ood has 4 episodes"),
    (_cut_short, "max_steps=100"),
    (_fewer_episodes, f"{N - 1} episodes per task and split; the leaderboard needs {N}"),
    (_break_schema, "episodes/0: 'seed' is a required property"),
    (_invalid_success, "episodes/0 (InsertBench/Plug-v1 id #0) is a success with physics_valid false"),
    (_success_before_the_hold, "is a success at 0.2 s, sooner than the 0.5 s the part must stay seated"),
    (_success_after_the_end, "is a success at 12 s, after the episode ended at 10 s"),
    (_edit_clearance, "tasks/InsertBench/MetalPart-0.01mm-v1/clearance_mm is 0.28, but InsertBench/MetalPart-0.01mm-v1 "
                      "has 0.01 mm"),
    (_unprivileged_expert, "insertbench.harness.reference:scripted is privileged (it acts on the true poses); "
                           "the file says privileged=False"),
    (_privileged_push, "blind_push is not privileged; the file says privileged=True"),
    (_reference_name_on_another_factory, "policy 'scripted' is the reference policy "
                                         "insertbench.harness.reference:scripted, but the file's factory is pkg.mod:make"),
    (_privileged_pose_servo, "pose_servo is not privileged; the file says privileged=True"),
    (_pose_servo_name_on_another_factory, "policy 'pose-servo' is the reference policy "
                                          "insertbench.harness.reference:pose_servo, but the file's factory is pkg.mod:make"),
])
def test_inconsistent_files_are_rejected_with_the_reason(fingerprints, tamper, reason):
    doc = make_doc(fingerprints)
    tamper(doc)
    v = _check(doc, fingerprints)
    assert v.status == "rejected" and reason in "; ".join(v.reasons), v.reasons


def test_files_for_other_task_geometry_or_versions_are_stale(fingerprints):
    doc = make_doc(fingerprints)
    doc["tasks"]["InsertBench/USBC-v1"]["asset_hash"] = "0" * 16
    doc["tasks"]["InsertBench/Plug-v1"]["spec_hash"] = "0" * 16
    v = _check(doc, fingerprints)
    assert v.status == "stale"
    assert "USBC-v1: asset hash changed" in v.reasons[0] and "Plug-v1: spec hash" in v.reasons[0]
    doc = make_doc(fingerprints)
    doc["tasks"]["InsertBench/MetalPart-0.01mm-v1"]["physics_hash"] = "0" * 16  # another compliance, timestep...
    doc["tasks"]["InsertBench/MetalPart-0.08mm-v1"]["pose_noise_scale"] = 0.25
    reasons = _check(doc, fingerprints).reasons[0]
    assert "MetalPart-0.01mm-v1: physics hash changed" in reasons and "MetalPart-0.08mm-v1: pose noise scale" in reasons
    doc = make_doc(fingerprints)
    doc["insertbench_version"] = "0.0.1"
    assert "insertbench 0.0.1" in _check(doc, fingerprints).reasons[0]


def test_only_salted_files_checked_against_the_salt_are_verified(fingerprints):
    doc = make_doc(fingerprints, salt="s3cret")
    assert _check(doc, fingerprints, salt="s3cret").verified
    unchecked = _check(doc, fingerprints)
    assert unchecked.status == "ok" and not unchecked.verified and "not checked" in unchecked.reasons[0]
    assert _check(doc, fingerprints, salt="other").status == "rejected"
    doc["episodes"][0]["seed"] += 1  # a salted file with a seed off the salted list
    doc["summary"] = results.summarise(doc["episodes"], TASKS, ["id", "ood"])
    assert "foreign seeds" in _check(doc, fingerprints, salt="s3cret").reasons[0]
    assert not _check(make_doc(fingerprints), fingerprints, salt="s3cret").verified  # public seeds


def test_the_leaderboard_renders_the_papers_tables_and_the_plot(fingerprints, tmp_path):
    folder = tmp_path / "results"
    folder.mkdir()
    again = make_doc(fingerprints, "method-b", tasks=TASKS[:1], splits=("id",), successes=0)
    again["policy"]["kwargs"] = {"execution": "settle"}  # other settings: a row of its own
    docs = {"expert.json": make_doc(fingerprints, "scripted", privileged=True),
            "partial.json": make_doc(fingerprints, "method-b", tasks=TASKS[:2], splits=("id",), successes=3),
            "again.json": again,
            # the same method and settings on another task: the same row
            "method-b.json": make_doc(fingerprints, "method-b", tasks=TASKS[5:], splits=("id",), successes=1)}
    bad = make_doc(fingerprints, "cheater")
    _foreign_seed(bad)
    docs["cheater.json"] = bad
    docs["partial_copy.json"] = docs["partial.json"]  # one run submitted twice: one row
    for name, doc in docs.items():
        (folder / name).write_text(json.dumps(doc))
    (folder / "broken.json").write_text("{not json")

    report = leaderboard.build(folder, tmp_path / "board", required_episodes=N)
    status = {v.path.name: v.status for v in report.verdicts}
    assert status == {"expert.json": "ok", "partial.json": "ok", "again.json": "ok", "method-b.json": "ok",
                      "cheater.json": "rejected", "broken.json": "rejected", "partial_copy.json": "rejected"}
    copy = next(v for v in report.verdicts if v.path.name == "partial_copy.json")
    assert copy.reasons == ["an exact copy of partial.json"]
    text = report.readme.read_text()
    id_table = text[text.index("## In distribution"):text.index("## Out of distribution")]
    ood_table = text[text.index("## Out of distribution"):text.index("![")]
    # 5/5: 100 % with the Wilson interval [57, 100]; 3/5: 60 [23, 88]; the average pools the six
    # tasks (30/30: [89, 100]).
    assert "| `scripted` † | " + " | ".join(["100 [57, 100]"] * 6) + " | 100 [89, 100] |" in id_table
    # partial.json's two tasks and method-b.json's sixth (1/5) in one row; no average (three not run).
    assert "| `method-b` (method-b, partial) | 60 [23, 88] | 60 [23, 88] | — | — | — | 20 [4, 62] | — |" in id_table
    assert "| `method-b` (method-b, partial) | — | — | — | — | — | — | — |" in ood_table
    assert "| `method-b` (again) | 0 [0, 43] | — |" in id_table  # two rows of one policy: told apart
    assert "cheater" not in id_table and "foreign seeds" in text and "not readable as JSON" in text
    assert id_table.index("scripted") < id_table.index("method-b")  # best first
    for method in ("act", "rise", "spot", "posedp", "rpdp"):  # the paper's methods, not run: placeholders
        assert f"| `{method}` |" + " — |" * 7 in id_table and f"| `{method}` |" + " — |" * 7 in ood_table
    paper = text[text.index("## The paper's results"):]
    assert "| PoseDP | 100 | 100 | 90 | 100 | 70 | 30 | 81.7 |" in paper  # Table I
    assert "| RPDP | 80 | 90 | 70 | 90 | 60 | 80 | 78.3 |" in paper  # Table II
    assert report.plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and report.plot.stat().st_size > 10_000


def test_leaderboard_command_fails_when_a_file_is_rejected(fingerprints, tmp_path, capsys):
    folder = tmp_path / "results"
    folder.mkdir()
    (folder / "ok.json").write_text(json.dumps(make_doc(fingerprints)))
    argv = ["leaderboard", "--results", str(folder), "--out-dir", str(tmp_path), "--episodes", str(N)]
    assert main(argv) == 0
    doc = make_doc(fingerprints)
    _tamper_summary(doc)
    (folder / "bad.json").write_text(json.dumps(doc))
    assert main(argv) == 1
    assert "rejected  bad.json: summary disagrees" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="no results folder"):
        main(["leaderboard", "--results", str(tmp_path / "nope"), "--out-dir", str(tmp_path)])


def test_the_batch_size_is_part_of_a_rows_settings(fingerprints):
    # Batched sampling changes a policy's chunks in the last bits (docs/harness.md): a file run
    # with batches of 8 is a row of its own, labelled; one without the field (older files) is B = 1.
    batched, plain = make_doc(fingerprints, "posedp"), make_doc(fingerprints, "posedp")
    batched["settings"]["batch_size"] = 8
    results.validate(batched)
    verdicts = [_check(batched, fingerprints), _check(plain, fingerprints)]
    verdicts[0].path, verdicts[1].path = Path("posedp-b8.json"), Path("posedp.json")
    assert [v.status for v in verdicts] == ["ok", "ok"]
    rows = leaderboard.pool_rows(verdicts, N)
    labels = dict(zip((r.members[0].path for r in rows), leaderboard._labels(rows)))
    assert labels[Path("posedp-b8.json")] == "`posedp` (batch 8) (posedp-b8)"
    assert labels[Path("posedp.json")] == "`posedp`"


def _seed_file(fingerprints, seed, successes, n=2, **training):
    return make_doc(fingerprints, "posedp", successes=successes, n=n,
                    training={"seed": seed, "size": "cpu", "steps": 3000, **training})


def _verdicts(fingerprints, docs: dict):
    verdicts = [_check(doc, fingerprints) for doc in docs.values()]
    for v, name in zip(verdicts, docs):
        v.path = Path(name)
    return verdicts


def test_per_seed_files_pool_into_one_row_with_the_seed_range(fingerprints):
    # Three training seeds, 2 episodes per cell each (fewer than the N the protocol needs: a
    # per-seed file is accepted, its row pools them): 2/2, 1/2 and 0/2 succeed in every cell.
    docs = {f"posedp_s{seed}.json": _seed_file(fingerprints, seed, successes) for seed, successes in
            [(2, 0), (0, 2), (1, 1)]}
    verdicts = _verdicts(fingerprints, docs)
    assert [v.status for v in verdicts] == ["ok"] * 3
    (row,) = leaderboard.pool_rows(verdicts, N)
    assert [v.doc["policy"]["training"]["seed"] for v in row.members] == [0, 1, 2]
    cell = row.cell("InsertBench/USBC-v1", "ood")
    assert (cell.successes, cell.episodes, cell.seed_range) == (3, 6, (0.0, 1.0)) and row.ranked
    average = row.average("id")  # 12/12, 6/12, 0/12 over the six tasks
    assert (average.successes, average.episodes, average.seed_range) == (18, 36, (0.0, 1.0))
    table = leaderboard.table([row], "id")
    # 3/6 with its Wilson interval, then the per-seed range; the average 18/36.
    assert "| `posedp` (3 training seeds) | " + " | ".join(["50 [19, 81] (0–100)"] * 6) + \
        " | 50 [34, 66] (0–100) |" in table
    assert "| `posedp` |" not in table  # the paper's method has its row: no placeholder


def test_a_pooled_row_short_of_the_protocols_episodes_is_unranked(fingerprints):
    docs = {"posedp_s0.json": _seed_file(fingerprints, 0, 2), "posedp_s1.json": _seed_file(fingerprints, 1, 2),
            "weak.json": make_doc(fingerprints, "weak", successes=1)}
    rows = leaderboard.pool_rows(_verdicts(fingerprints, docs), N)
    # 4 pooled episodes per cell (< N = 5): shown after the ranked row though its rate is higher.
    assert [(r.doc["policy"]["id"], r.ranked) for r in rows] == [("weak", True), ("posedp", False)]
    assert leaderboard._labels(rows)[1] == "`posedp` (2 training seeds) (unranked)"
    # A third seed brings it to 6 per cell: ranked, and first.
    docs["posedp_s2.json"] = _seed_file(fingerprints, 2, 0)
    rows = leaderboard.pool_rows(_verdicts(fingerprints, docs), N)
    assert [(r.doc["policy"]["id"], r.ranked) for r in rows] == [("posedp", True), ("weak", True)]
    # A file without a training seed still needs the protocol's count.
    assert "2 episodes per task and split" in _check(make_doc(fingerprints, n=2), fingerprints).reasons[0]


@pytest.mark.parametrize("change", [
    lambda d: d["settings"].update(batch_size=8),  # batched sampling: its own row
    lambda d: d["policy"]["training"].update(size="paper"),  # another checkpoint family
    lambda d: d["policy"]["kwargs"].update(execution="settle"),
    lambda d: d["seeds"].update(mode="salted", salt_sha256="0" * 64),
    lambda d: d.update(insertbench_version="0.0.1"),
])
def test_files_of_other_settings_are_separate_rows(fingerprints, change):
    other = _seed_file(fingerprints, 1, 0)
    change(other)
    a, b = leaderboard.row_key(_seed_file(fingerprints, 0, 2)), leaderboard.row_key(other)
    assert a != b
    same = _seed_file(fingerprints, 1, 0, n=3)  # another seed, checkpoint and episode count ...
    same["settings"]["workers"] = 7  # ... and workers: how a run was made, not what was run
    assert leaderboard.row_key(same) == a
    # ... and other tasks, or another task record (that cell is stale, not another method).
    assert leaderboard.row_key(make_doc(fingerprints, "posedp", tasks=TASKS[:2], n=2,
                                        training={"seed": 4, "size": "cpu", "steps": 3000})) == a
    assert leaderboard.row_key(make_doc(fingerprints, "posedp")) != a  # no training record: another row


def test_separate_rows_of_one_method_are_told_apart(fingerprints):
    paper = _seed_file(fingerprints, 0, 1, size="paper")
    docs = {"posedp_s0.json": _seed_file(fingerprints, 0, 2), "posedp_s1.json": _seed_file(fingerprints, 1, 2),
            "posedp_paper_s0.json": paper}
    rows = leaderboard.pool_rows(_verdicts(fingerprints, docs), N)
    assert leaderboard._labels(rows) == ["`posedp` (2 training seeds) (posedp_s0, posedp_s1) (unranked)",
                                         "`posedp` (1 training seed) (posedp_paper_s0) (unranked)"]


def test_a_second_file_of_a_cell_is_rejected(fingerprints, tmp_path):
    folder = tmp_path / "results"
    folder.mkdir()
    docs = {"a_s0.json": _seed_file(fingerprints, 0, 2), "b_s0.json": _seed_file(fingerprints, 0, 1),
            "c_s1.json": _seed_file(fingerprints, 1, 0), "d_paper_s0.json": _seed_file(fingerprints, 0, 0, size="paper"),
            "e.json": make_doc(fingerprints, "weak", tasks=TASKS[:1]),
            "f.json": make_doc(fingerprints, "weak", tasks=TASKS[:2], successes=0)}
    for name, doc in docs.items():
        (folder / name).write_text(json.dumps(doc))
    report = leaderboard.build(folder, tmp_path / "board", required_episodes=N)
    status = {v.path.name: (v.status, v.reasons) for v in report.verdicts}
    assert status["b_s0.json"] == ("rejected", [f"{TASKS[0]} / id of this method, settings and training seed 0 is "
                                                "already in a_s0.json: one file per cell"])
    # Without a training seed the same: f.json measures e.json's first task again.
    assert status["f.json"] == ("rejected", [f"{TASKS[0]} / id of this method, settings is already in e.json: "
                                             "one file per cell"])
    assert all(status[n][0] == "ok" for n in ("a_s0.json", "c_s1.json", "d_paper_s0.json", "e.json"))
    text = report.readme.read_text()
    assert "| `posedp` (2 training seeds) (a_s0, c_s1) (unranked) | 50 [15, 85] (0–100) |" in text
    assert "| `a_s0.json` | ok | `posedp` | 0 | public |" in text  # the training seed per file


def _stale_on(doc, task):
    doc["tasks"][task]["physics_hash"] = "0" * 16  # run before that task's physics changed


def test_a_rerun_of_the_changed_task_replaces_only_its_stale_cells(fingerprints, tmp_path):
    folder = tmp_path / "results"
    folder.mkdir()
    old = make_doc(fingerprints, "scripted", privileged=True, successes=4)  # all six tasks, 4/5 each
    _stale_on(old, TASKS[0])
    (folder / "scripted.json").write_text(json.dumps(old))
    report = leaderboard.build(folder, tmp_path / "board", required_episodes=N)
    assert [v.status for v in report.verdicts] == ["stale"]
    assert report.verdicts[0].stale_tasks == {TASKS[0]: "physics hash changed"}
    text = report.readme.read_text()
    # Until the task is rerun: the row is stale, its first cell marked, the others not.
    assert "| `scripted` † (stale) | 80 [38, 96] (stale) | 80 [38, 96] | " in text

    rerun = make_doc(fingerprints, "scripted", privileged=True, tasks=TASKS[:1], successes=5)
    (folder / "scripted-rerun.json").write_text(json.dumps(rerun))
    report = leaderboard.build(folder, tmp_path / "board", required_episodes=N)
    assert {v.path.name: v.status for v in report.verdicts} == {"scripted.json": "stale", "scripted-rerun.json": "ok"}
    (row,) = leaderboard.pool_rows(report.verdicts, N)
    assert not row.stale and row.ranked
    assert row.sources[TASKS[0], "ood"][None].path.name == "scripted-rerun.json"
    assert row.sources[TASKS[1], "ood"][None].path.name == "scripted.json"
    text = report.readme.read_text()
    # The rerun's 5/5 on the first task, the old file's 4/5 on the five others: 29/30 on average.
    assert ("| `scripted` † | 100 [57, 100] | " + " | ".join(["80 [38, 96]"] * 5) + " | 83 [66, 93] |") in text
    assert "its Plug cells are taken from scripted-rerun.json" in text  # the Files table says so


def test_a_cell_no_file_holds_fresh_comes_from_the_newest_stale_file(fingerprints):
    older, newer = (make_doc(fingerprints, "method-a", tasks=TASKS[:1], successes=k) for k in (1, 3))
    for doc, created in ((older, "2026-01-01T00:00:00+00:00"), (newer, "2026-02-01T00:00:00+00:00")):
        _stale_on(doc, TASKS[0])
        doc["created"] = created
    verdicts = _verdicts(fingerprints, {"a.json": newer, "b.json": older})
    assert [v.status for v in verdicts] == ["stale", "stale"]
    (row,) = leaderboard.pool_rows(verdicts, N)
    cell = row.cell(TASKS[0], "id")
    assert (cell.successes, cell.stale, row.stale) == (3, True, True)
    verdicts = _verdicts(fingerprints, {"a.json": older, "b.json": newer})  # not by name
    assert leaderboard.pool_rows(verdicts, N)[0].cell(TASKS[0], "id").successes == 3


def test_a_training_record_needs_its_seed(fingerprints):
    doc = _seed_file(fingerprints, 0, 2)
    del doc["policy"]["training"]["seed"]
    assert "'seed' is a required property" in _check(doc, fingerprints).reasons[0]
