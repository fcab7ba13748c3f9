"""Policies load by entry point (the reference ones and a third party's alike) or import path."""

import pytest

from entry_point_helpers import declared_policy_entry_points, write_dist_info
from insertbench.harness.loading import ENTRY_POINT_GROUP, PolicyNotFound, checkpoint_hash, load_factory, resolve
from insertbench.harness.protocol import check_policy, is_privileged


def test_every_policy_pyproject_declares_resolves_by_name_and_builds():
    declared = declared_policy_entry_points()
    # The reference policies (the learned ones, posedp, spot, rpdp, rpdp-cat, act, rise and sb3,
    # need a checkpoint: tests/policies, tests/baselines).
    assert set(declared) == {"scripted", "pose-servo", "blind-push", "random", "posedp", "spot", "rpdp", "rpdp-cat",
                             "act", "rise", "sb3"}
    privileged = {}
    for name in ("scripted", "pose-servo", "blind-push", "random"):
        target = declared[name]
        ref = resolve(name)
        assert ref.target == target and ref.source.startswith("entry point") and ref.policy_id == name
        policy = load_factory(ref.target)()
        check_policy(policy)
        privileged[name] = is_privileged(policy)
    assert privileged == {"scripted": True, "pose-servo": False, "blind-push": False, "random": False}


def test_a_third_party_entry_point_resolves_like_the_reference_ones(tmp_path, monkeypatch):
    write_dist_info(tmp_path, "thirdparty-policies", "1.0",
                    {ENTRY_POINT_GROUP: {"my-policy": "harness_test_policies:misbehaving"}})
    monkeypatch.syspath_prepend(str(tmp_path))
    ref = resolve("my-policy")
    assert ref.target == "harness_test_policies:misbehaving" and "thirdparty-policies" in ref.source
    policy = load_factory(ref.target)(None, plan={})
    assert check_policy(policy) == ("ee_pose",)


def test_a_name_two_distributions_claim_is_refused(tmp_path, monkeypatch):
    for dist, target in (("one", "pkg_one:make"), ("two", "pkg_two:make")):
        write_dist_info(tmp_path / dist, dist, "1.0", {ENTRY_POINT_GROUP: {"clash": target}})
        monkeypatch.syspath_prepend(str(tmp_path / dist))
    with pytest.raises(PolicyNotFound, match="claimed by several"):
        resolve("clash")


def test_import_paths_load_without_installation():
    ref = resolve("harness_test_policies:misbehaving")
    assert ref.source == "import path"
    assert callable(load_factory(ref.target))


@pytest.mark.parametrize("spec,match", [("no-such-policy", "unknown policy"), ("", "empty"),
                                        ("harness_test_policies:nothing_here", "no attribute")])
def test_unknown_policies_say_what_is_available(spec, match):
    with pytest.raises(PolicyNotFound, match=match):
        load_factory(resolve(spec).target)


def test_unknown_names_list_the_installed_policies():
    with pytest.raises(PolicyNotFound, match="scripted"):
        resolve("no-such-policy")


def test_checkpoint_hash_covers_file_and_folder_contents(tmp_path):
    f = tmp_path / "model.pt"
    f.write_bytes(b"weights v1")
    h1 = checkpoint_hash(str(f))
    f.write_bytes(b"weights v2")
    assert checkpoint_hash(str(f)) != h1 and len(h1) == 64
    d = tmp_path / "ckpt"
    (d / "sub").mkdir(parents=True)
    (d / "sub" / "a.bin").write_bytes(b"a")
    h_dir = checkpoint_hash(str(d))
    (d / "sub" / "a.bin").rename(d / "b.bin")  # same bytes, another name
    assert checkpoint_hash(str(d)) != h_dir
    assert checkpoint_hash(None) is None
    with pytest.raises(FileNotFoundError):
        checkpoint_hash(str(tmp_path / "missing"))
