"""The one form of a CLI user error: ``surround-aug COMMAND: error: MESSAGE`` on stderr, exit status 2 (as argparse's
own usage errors), before any data is read."""

from __future__ import annotations

import sys
from typing import NoReturn


def usage_error(command: str, message: str) -> NoReturn:
    """Print ``surround-aug COMMAND: error: MESSAGE`` to stderr and exit with status 2."""
    print(f"surround-aug {command}: error: {message}", file=sys.stderr)
    raise SystemExit(2)
