"""Shared test settings."""

import pytest
import torch


@pytest.fixture(autouse=True)
def one_thread():
    """One torch thread per test: the small networks and batches of the suite run faster on one
    thread of a 2-core machine than on two, and tests stay independent of the machine's load."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
