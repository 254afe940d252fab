"""The measure-zero part of Theorems 7-8: runs from rest near the inverted attitude, the fit of
their settle times against log10(1 / delta), and the escape rate of the linearisation (29) at M_inv."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..._core import State, axis_angle
from ...analysis import EquilibriumSet, linearisation_eq29
from .columns import _table
from .config import PLANTS, BasinConfig

__all__ = [
    "NEAR_INVERTED_DELTAS",
    "escape_fit",
    "inverted_escape_rate",
    "near_inverted",
    "near_inverted_states",
]


#: Angular distances from the inverted attitude [rad] of :func:`near_inverted`: 1e-8 .. 1e-1.
#: Below ~1e-8 the integration error (atol = 1e-9) is of the size of the perturbation itself.
NEAR_INVERTED_DELTAS = tuple(10.0**-k for k in range(8, 0, -1))


def near_inverted_states(config: BasinConfig, deltas: Sequence[float] = NEAR_INVERTED_DELTAS) -> list[State]:
    """Initial states at rest, the VCP where the study starts it, tilted pi - delta about horizontal
    axes at golden-angle azimuths (k * 2.39996 rad for the k-th delta)."""
    runner = config.runner()
    out = []
    for k, delta in enumerate(deltas):
        if not (isinstance(delta, (float, int, np.floating)) and 0 < delta < math.pi):
            raise ValueError(f"deltas must lie in (0, pi) [rad], got {delta!r} at position {k}")
        psi = k * math.pi * (3 - math.sqrt(5))
        out.append(
            runner.make_initial_condition(axis_angle([math.cos(psi), math.sin(psi), 0.0], math.pi - delta))[0]
        )
    return out


def near_inverted(config: BasinConfig, deltas: Sequence[float] = NEAR_INVERTED_DELTAS) -> np.ndarray:
    """Theorems 7-8, the measure-zero part: runs from rest at pi - delta from the inverted attitude
    (:func:`near_inverted_states`), as a basin table (index = position in ``deltas``). Each decade
    closer to M_inv should add ln(10) / lambda to the settle time, lambda the unstable eigenvalue of
    the linearisation (29) (:func:`escape_fit`)."""
    runner = config.runner()
    return _table(
        [runner.run_initial_conditions(near_inverted_states(config, deltas), threads=config.threads)]
    )


def escape_fit(table: np.ndarray) -> dict[str, float]:
    """Least-squares line settle_time = a + b log10(1 / delta) through the UPRIGHT rows of a
    :func:`near_inverted` table (delta = pi - tilt0), and the prediction b = ln(10) / lambda of the
    linearisation (29) at M_inv (corrected: damping b_w alpha / (m gamma)) for the study's plant."""
    up = table[table["outcome"] == "UPRIGHT"]
    x = np.log10(1.0 / np.radians(180.0 - up["tilt0_deg"]))
    b, a = np.polyfit(x, up["settle_time_s"], 1) if len(up) >= 2 else (math.nan, math.nan)
    return {"seconds_per_decade": float(b), "intercept_s": float(a), "runs": int(len(up))}


def inverted_escape_rate(config: BasinConfig) -> float:
    """The positive eigenvalue lambda [1/s] of the linearisation (29) at M_inv, corrected (docs/errata.md,
    E1): x'' = -(b_w alpha / (m gamma)) x' + g / (l gamma) x, for the study's plant and alpha;
    the largest real part of :func:`vcpflight.analysis.linearisation_eq29`'s eigenvalues (the study
    builds no controller; for one, :func:`vcpflight.analysis.inverted_escape_rate`)."""
    p = PLANTS[config.plant]()
    lin = linearisation_eq29(p, config.alpha, config.k_w, EquilibriumSet.inverted, p.b_w)
    return float(np.max(lin.eigenvalues.real))
