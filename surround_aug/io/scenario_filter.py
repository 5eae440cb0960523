"""Scenario selection for nuPlan logs: by type, by token list, by log name, thinned in time.

Reads the scenario-filter YAML files nuPlan users already have: nuplan-devkit's
``scenario_filter`` configs and their planTF / tuplan_garage copies (``val14``,
``test14-hard``, ``random14``, ...). The keys understood are the devkit's own:
``scenario_types``, ``scenario_tokens``, ``log_names``, ``num_scenarios_per_type``
and ``timestamp_threshold_s``; other keys of those files (``map_names``,
``expand_scenarios``, ``remove_invalid_goals``, ...) are ignored and listed in
:attr:`ScenarioFilter.ignored_keys`. Tokens are 16-digit lowercase hex strings
(the devkit's ``bytes.hex()`` of the 8-byte BLOB); YAML may have parsed an
unquoted all-digit token as an int, or one like ``1e5...`` as a float, so the
reader rejects any token that is not a string of 16 hex digits, naming it.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from surround_aug.errors import DataFormatError

#: Length of a token as hex (8 bytes).
TOKEN_HEX_LENGTH = 16
_HEX = re.compile(r"^[0-9a-f]{16}$")
#: Keys read from a scenario-filter YAML.
KNOWN_KEYS = ("scenario_types", "scenario_tokens", "log_names", "num_scenarios_per_type", "timestamp_threshold_s")


def check_token(token: object, file: str, element: str) -> str:
    """``token`` as 16 lowercase hex digits; :class:`DataFormatError` naming ``file``/``element`` otherwise."""
    if not isinstance(token, str):
        raise DataFormatError(
            file, element, f"token {token!r} is a {type(token).__name__}, not a string: quote tokens in YAML"
        )
    tok = token.strip().lower()
    if not _HEX.match(tok):
        raise DataFormatError(file, element, f"token {token!r} is not {TOKEN_HEX_LENGTH} hex digits (8 bytes)")
    return tok


def _str_list(value: object, file: str, key: str) -> tuple[str, ...] | None:
    if value is None:
        return None
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list):
        raise DataFormatError(file, key, f"expected a list, got {type(value).__name__}")
    return tuple(value)


@dataclass(frozen=True)
class ScenarioFilter:
    """Which tagged frames of a log become scenarios.

    Attributes:
        scenario_types: keep these types only (None: all types).
        scenario_tokens: keep these lidar_pc tokens only (16 hex digits; None: all).
        log_names: keep logs whose ``.db`` stem is listed (None: all).
        num_scenarios_per_type: at most this many per type and log, in time order (None: no cap).
        timestamp_threshold_s: within a type and log, drop a scenario closer than this (s) to the
            previous kept one (None: keep all), as the devkit's ``timestamp_threshold_s``.
        ignored_keys: keys of the YAML that this reader does not use.
    """

    scenario_types: tuple[str, ...] | None = None
    scenario_tokens: tuple[str, ...] | None = None
    log_names: tuple[str, ...] | None = None
    num_scenarios_per_type: int | None = None
    timestamp_threshold_s: float | None = None
    ignored_keys: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        if self.scenario_tokens is not None:
            toks = tuple(check_token(t, "<ScenarioFilter>", "scenario_tokens") for t in self.scenario_tokens)
            object.__setattr__(self, "scenario_tokens", toks)
        if self.num_scenarios_per_type is not None and self.num_scenarios_per_type < 1:
            raise ValueError(f"num_scenarios_per_type must be >= 1, got {self.num_scenarios_per_type}")
        if self.timestamp_threshold_s is not None and self.timestamp_threshold_s < 0:
            raise ValueError(f"timestamp_threshold_s must be >= 0, got {self.timestamp_threshold_s}")

    @classmethod
    def from_yaml(cls, path: str | Path) -> ScenarioFilter:
        """Read a devkit / planTF / tuplan_garage scenario-filter YAML (see the module docstring)."""
        file = str(path)
        try:
            doc = yaml.safe_load(Path(path).read_text())
        except yaml.YAMLError as exc:
            raise DataFormatError(file, "yaml", f"not valid YAML: {exc}") from exc
        if doc is None:
            doc = {}
        if not isinstance(doc, dict):
            raise DataFormatError(file, "yaml", f"expected a mapping of filter keys, got {type(doc).__name__}")
        tokens = _str_list(doc.get("scenario_tokens"), file, "scenario_tokens")
        if tokens is not None:
            tokens = tuple(check_token(t, file, f"scenario_tokens[{i}]") for i, t in enumerate(tokens))
        num = doc.get("num_scenarios_per_type")
        thr = doc.get("timestamp_threshold_s")
        return cls(
            scenario_types=_str_list(doc.get("scenario_types"), file, "scenario_types"),
            scenario_tokens=tokens,
            log_names=_str_list(doc.get("log_names"), file, "log_names"),
            num_scenarios_per_type=None if num is None else int(num),
            timestamp_threshold_s=None if thr is None else float(thr),
            ignored_keys=tuple(sorted(k for k in doc if k not in KNOWN_KEYS)),
        )

    def accepts_log(self, log_name: str) -> bool:
        return self.log_names is None or log_name in self.log_names

    def select(self, tokens: Sequence[str], types: Sequence[str], timestamps_us: np.ndarray) -> np.ndarray:
        """Indices ``(K,)`` of the kept candidates of one log, in time order.

        Args:
            tokens: ``(N,)`` hex lidar_pc tokens of the tagged frames.
            types: ``(N,)`` their scenario types.
            timestamps_us: ``(N,)`` int64 lidar_pc timestamps, microseconds.
        """
        tokens = np.asarray(tokens, dtype=object)
        types = np.asarray(types, dtype=object)
        ts = np.asarray(timestamps_us, np.int64)
        keep = np.ones(len(tokens), bool)
        if self.scenario_types is not None:
            keep &= np.isin(types, list(self.scenario_types))
        if self.scenario_tokens is not None:
            keep &= np.isin(tokens, list(self.scenario_tokens))
        idx = np.flatnonzero(keep)
        idx = idx[np.argsort(ts[idx], kind="stable")]
        if self.timestamp_threshold_s is None and self.num_scenarios_per_type is None:
            return idx
        out = []
        for kind in dict.fromkeys(types[idx].tolist()):  # per type: a short sequential scan in time order
            rows = idx[types[idx] == kind]
            kept, last = [], None
            for r in rows:
                if self.timestamp_threshold_s is not None and last is not None:
                    if (ts[r] - last) < self.timestamp_threshold_s * 1e6:
                        continue
                kept.append(r)
                last = ts[r]
                if self.num_scenarios_per_type is not None and len(kept) >= self.num_scenarios_per_type:
                    break
            out.extend(kept)
        return np.asarray(sorted(out, key=lambda r: (ts[r], r)), np.int64)
