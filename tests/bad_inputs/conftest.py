"""The bad-input suite builds its files with the readers' own test builders (tests/io, tests/nuplan)."""

import sys
from pathlib import Path

for folder in ("io", "nuplan"):
    path = str(Path(__file__).resolve().parents[1] / folder)
    if path not in sys.path:
        sys.path.insert(0, path)
