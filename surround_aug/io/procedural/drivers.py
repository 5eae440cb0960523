"""Driver types: a spread of desired speed, following headway, acceleration and lane-change politeness.

Off by default (``ProceduralConfig.driver_types = ()``): every car draws its IDM parameters from one set of
ranges (``generator._vehicle_params``), which every archived result was generated with. With driver types on,
each car (not trucks, buses or bicycles) is drawn a type by weight and its parameters from that type's ranges,
from a generator of its own (``[seed, index, DRIVER_STREAM]``), so the rest of the scene draws as before.

The ranges follow the IDM and MOBIL values of Treiber & Kesting, *Traffic Flow Dynamics* (2013), Table 11.2 and
Sec. 14.3 (desired time gap 1-2 s, minimum gap 1-5 m, acceleration 0.3-3 m/s^2, comfortable deceleration
0.5-3 m/s^2, MOBIL's safe deceleration up to 4 m/s^2). ``normal`` keeps the single-type ranges. Politeness here is
the lane changer's own acceptance: the time headway it needs to the new leader and follower
(``lc_headway``, s, on top of :data:`~surround_aug.io.procedural.traffic.LC_GAP`) and the braking it accepts to
impose on the new follower (``lc_safe_decel``, m/s^2, MOBIL's safety criterion); an aggressive driver cuts in
closer ahead of others.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Third seed word of the generator of a scene's driver-type draws (``[seed, index, DRIVER_STREAM]``).
DRIVER_STREAM = 2


@dataclass(frozen=True)
class DriverType:
    """Parameter ranges ``(low, high)`` of one driver type, drawn uniformly per car.

    Attributes:
        share: default relative frequency.
        speed_factor: desired speed / speed limit (at most ``generator.MAX_SPEED_FACTOR``, which sizes the maps).
        headway: IDM desired time gap, s. a_max: IDM acceleration, m/s^2. b_comf: IDM comfortable braking, m/s^2.
        s0: IDM minimum gap, m. lc_headway: s, lane-change gap headway. lc_safe_decel: m/s^2, the most braking a
            lane change may ask of the new follower.
    """

    share: float
    speed_factor: tuple[float, float]
    headway: tuple[float, float]
    a_max: tuple[float, float]
    b_comf: tuple[float, float]
    s0: tuple[float, float]
    lc_headway: float
    lc_safe_decel: float


DRIVER_TYPES: dict[str, DriverType] = {
    "cautious": DriverType(0.25, (0.80, 0.95), (1.6, 2.4), (1.0, 1.5), (1.5, 2.0), (2.0, 3.0), 1.0, 1.0),
    "normal": DriverType(0.50, (0.85, 1.10), (1.0, 1.8), (1.2, 2.0), (1.8, 2.8), (1.5, 2.5), 0.6, 2.0),
    "aggressive": DriverType(0.25, (1.00, 1.10), (0.6, 1.1), (1.8, 2.6), (2.5, 3.5), (1.0, 2.0), 0.3, 3.5),
}
#: The fields a driver type draws, as the vehicle parameter names of ``generator._vehicle_params``.
RANGED = ("speed_factor", "headway", "a_max", "b_comf", "s0")


def check_driver_types(names: tuple[str, ...], weights: tuple[float, ...]) -> None:
    """Raise ``ValueError`` for an unknown name or weights that do not give one non-negative weight per name."""
    unknown = [name for name in names if name not in DRIVER_TYPES]
    if unknown:
        raise ValueError(f"unknown driver types {unknown}; known: {sorted(DRIVER_TYPES)}")
    if weights and (len(weights) != len(names) or min(weights) < 0 or sum(weights) <= 0):
        raise ValueError(f"driver_type_weights {weights} must give one non-negative weight per driver type {names}")


def draw_driver_types(
    cars: np.ndarray, names: tuple[str, ...], weights: tuple[float, ...], rng: np.random.Generator
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Types and parameters of the ``cars`` (``(A,)`` bool) of a scene.

    Returns ``type_index (A,)`` int64 into ``names`` (-1 for the rows that are not cars) and, per field of
    :data:`RANGED` plus ``lc_headway`` and ``lc_safe_decel``, an ``(A,)`` float64 array (NaN where not a car)."""
    a = len(cars)
    w = np.asarray(weights or [DRIVER_TYPES[n].share for n in names], float)
    picked = np.minimum(np.searchsorted(np.cumsum(w / w.sum()), rng.random(a), side="right"), len(names) - 1)
    types = [DRIVER_TYPES[n] for n in names]
    u = rng.random((len(RANGED), a))  # one uniform per field and car, scaled into its type's range
    params: dict[str, np.ndarray] = {}
    for f, field_name in enumerate(RANGED):
        lo = np.array([getattr(t, field_name)[0] for t in types])[picked]
        hi = np.array([getattr(t, field_name)[1] for t in types])[picked]
        params[field_name] = np.where(cars, lo + (hi - lo) * u[f], np.nan)
    for field_name in ("lc_headway", "lc_safe_decel"):
        params[field_name] = np.where(cars, np.array([getattr(t, field_name) for t in types])[picked], np.nan)
    return np.where(cars, picked, -1).astype(np.int64), params
