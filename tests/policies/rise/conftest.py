"""The RISE-like tests run on one torch thread (the demos they train on, ``cloud_demo`` and
``cloud_dataset``, are tests/policies/conftest.py's)."""

import pytest
import torch


@pytest.fixture(autouse=True)
def one_torch_thread():
    """One torch thread, as ``insertbench train`` defaults to: on a shared, oversubscribed
    machine two threads were measured 20x slower per sample than one."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
