"""Saving a recorded demonstration as a Minari dataset in a temporary folder, for the
policy tests' dataset fixtures (tests/policies/conftest.py and the policies' own)."""

import pytest

from insertbench.demos import DemoConfig


def dataset_folder(config: DemoConfig, demo, tmp_path_factory) -> str:
    """``demo`` (recorded with ``config``) saved as a Minari dataset; the dataset's folder
    (what ``--dataset`` takes besides an id, without MINARI_DATASETS_PATH set)."""
    import minari

    from insertbench.demos import Generated, save_dataset

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MINARI_DATASETS_PATH", str(tmp_path_factory.mktemp("minari")))
        ds_id = save_dataset(Generated(config, [demo])).id
        return str(minari.storage.get_dataset_path(ds_id))
