"""Shared fixtures: the real data folder (skip with a reason when absent), threads."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")
# DrivingDataModule keeps selection indices under $XDG_CACHE_HOME: the tests' (and their subprocesses') go to a
# folder of this session, never the user's cache
os.environ["XDG_CACHE_HOME"] = tempfile.mkdtemp(prefix="surround-aug-tests-cache-")

SHARED_DATA = Path(
    os.environ.get("SURROUND_AUG_SHARED_DATA", Path(__file__).resolve().parents[1] / ".." / "shared" / "data")
).resolve()


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """``../shared/data``; tests that need it skip, saying why, when it is absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"real data not found at {SHARED_DATA} (set SURROUND_AUG_SHARED_DATA)")
    return SHARED_DATA


@pytest.fixture(autouse=True, scope="session")
def _torch_threads():
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover
        pass


@pytest.fixture
def cli_error(capsys):
    """``cli_error(argv) -> stderr`` of a ``surround-aug`` user error: asserts it exits with status 2 and prints one
    ``surround-aug COMMAND: error: ...`` line, no traceback."""
    from surround_aug.cli import main

    def run(argv: list[str]) -> str:
        capsys.readouterr()
        try:
            code = main(argv)
        except SystemExit as exit_info:
            code = exit_info.code
        err = capsys.readouterr().err.strip()
        assert code == 2, err
        assert err.startswith(f"surround-aug {argv[0]}: error: ") and "\n" not in err and "Traceback" not in err, err
        return err

    return run
