"""Shared fixtures: the paper's parameter set, and one folder of compiled libraries per session."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator

import pytest

from wheelhop.model.physics.parameters import Parameters


@pytest.fixture(scope="session", autouse=True)
def compiled_library_folder(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Compiled libraries go to one folder for the whole session (each is compiled once, shared by
    every test that needs it, and the user's cache is left alone)."""
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):  # one folder for all workers: each library is compiled once
        root = root.parent
    folder = root / "wheelhop-cache"
    folder.mkdir(exist_ok=True)
    previous = os.environ.get("WHEELHOP_CACHE")
    os.environ["WHEELHOP_CACHE"] = str(folder)
    yield
    if previous is None:
        os.environ.pop("WHEELHOP_CACHE", None)
    else:
        os.environ["WHEELHOP_CACHE"] = previous


@pytest.fixture(scope="session")
def paper() -> Parameters:
    """Section 4's data (Table 1's case) with rho = 2400 kg/m^3."""
    return Parameters()


@pytest.fixture
def registered() -> Iterator[Callable[..., object]]:
    """``registered(REGISTRY, name, item)``: ``item`` registered under ``name`` for the test only
    (:meth:`~wheelhop.model.registry.Registry.temporarily`)."""
    with contextlib.ExitStack() as stack:
        yield lambda registry, name, item: stack.enter_context(registry.temporarily(name, item))
