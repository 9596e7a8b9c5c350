"""One ti.init per test session (CPU backend, project-local offline cache)."""

import pytest

from taichi_mps import runtime

runtime.init(arch="cpu")


@pytest.fixture(scope="session")
def arch():
    return runtime.current_arch()
