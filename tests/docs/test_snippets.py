"""Every Python and shell block of the README and docs/ either runs here (small, as written) or is marked
``<!-- not run: reason -->`` on the line before it."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
RUN_LANGUAGES = ("python", "bash", "sh", "shell", "console")
NOT_RUN = re.compile(r"^<!-- not run: (.+\S) -->$")


def _blocks(page: Path) -> list[tuple[int, str, str, str | None]]:
    """``(line, language, code, not-run reason)`` of every fenced block of ``page`` in a run language."""
    lines = page.read_text(encoding="utf-8").split("\n")
    out, i = [], 0
    while i < len(lines):
        fence = re.match(r"^```(\w*)\s*$", lines[i])
        if not fence:
            i += 1
            continue
        end = next(j for j in range(i + 1, len(lines)) if lines[j].startswith("```"))
        if fence.group(1) in RUN_LANGUAGES:
            marker = NOT_RUN.match(lines[i - 1]) if i else None
            out.append((i + 1, fence.group(1), "\n".join(lines[i + 1 : end]), marker.group(1) if marker else None))
        i = end + 1
    return out


def _shared_data() -> Path | None:
    env = os.environ.get("SURROUND_AUG_SHARED_DATA")
    path = Path(env) if env else ROOT.parent / "shared" / "data"
    return path if path.is_dir() else None


def _python_blocks() -> list[tuple[str, str]]:
    return [
        (f"{page.relative_to(ROOT).as_posix()}:{line}", code)
        for page in PAGES
        for line, language, code, reason in _blocks(page)
        if language == "python" and reason is None
    ]


def test_every_shell_block_is_marked_with_why_it_is_not_run() -> None:
    unmarked = [
        f"{page.relative_to(ROOT).as_posix()}:{line}"
        for page in PAGES
        for line, language, _, reason in _blocks(page)
        if language != "python" and reason is None
    ]
    assert unmarked == []


@pytest.mark.e2e
@pytest.mark.parametrize(("where", "code"), _python_blocks(), ids=[w for w, _ in _python_blocks()])
def test_python_block_runs(where: str, code: str, tmp_path: Path) -> None:
    """Each unmarked Python block runs as written in a fresh interpreter, from an empty folder beside a link to
    the shared data (so ``../shared/data`` reads it, and anything the block writes stays in the folder)."""
    cwd = tmp_path / "repo"
    cwd.mkdir()
    shared = _shared_data()
    if "../shared" in code:
        if shared is None:
            pytest.skip(f"{where} reads ../shared/data, which is not on this machine")
        (tmp_path / "shared").mkdir()
        (tmp_path / "shared" / "data").symlink_to(shared)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, f"{where}:\n{out.stderr[-3000:]}"
