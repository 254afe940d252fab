"""Saving, loading and interpolating simulation results (:class:`vcpflight.SimulationResult`).

A :class:`~vcpflight.SimulationResult` is the one result type of a run: its arrays are
read-only NumPy views of the C++ storage. The methods :meth:`SimulationResult.save_npz`,
:meth:`SimulationResult.load_npz` and :meth:`SimulationResult.at` call the functions here.

A saved run is a compressed NumPy ``.npz``: one array per name of
:meth:`SimulationResult.array_names` and a JSON string ``info`` (success, message, flag_name,
flag, t_end, stats, meta, units), readable without vcpflight.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ._core import SimulationResult

__all__ = ["interpolate", "load_npz", "save_npz"]

UNITS = "SI: t [s], r [m], v [m/s], omega [rad/s], b_hat [N s/m], u = (T [m/s^2], tau [N m])"


def save_npz(result: SimulationResult, path: str | Path) -> Path:
    """Save ``result`` to a compressed ``.npz`` (its arrays and a JSON string ``info``); ``.npz`` is
    appended to ``path`` if it has another suffix. Returns the path written."""
    path = Path(path)
    if path.suffix != ".npz":  # NumPy would add it, and the path returned would not exist
        path = path.with_name(path.name + ".npz")
    path.parent.mkdir(parents=True, exist_ok=True)
    info = {
        "success": result.success,
        "message": result.message,
        "flag_name": result.flag_name,
        "flag": result.flag,
        "t_end": result.t_end,
        "stats": result.stats,
        "meta": result.meta,
        "units": UNITS,
    }
    arrays = {name: getattr(result, name) for name in SimulationResult.array_names()}
    np.savez_compressed(path, **arrays, info=np.array(json.dumps(info)))
    return path


def load_npz(path: str | Path) -> SimulationResult:
    """Load a file written by :func:`save_npz` (older files lack z and the sensing and wind arrays:
    they load with z = b_hat and no sensing or wind rows)."""
    with np.load(Path(path), allow_pickle=False) as data:
        info: dict[str, Any] = json.loads(str(data["info"]))
        arrays = {name: data[name] for name in SimulationResult.array_names() if name in data.files}
    return SimulationResult.from_arrays(
        arrays,
        success=bool(info["success"]),
        message=str(info["message"]),
        flag_name=str(info["flag_name"]),
        flag=int(info["flag"]) if "flag" in info else None,  # files from before the flag was saved lack it
        t_end=float(info["t_end"]),
        stats=dict(info["stats"]),
        meta=dict(info["meta"]),
    )


def interpolate(result: SimulationResult, time: float, name: str) -> np.ndarray:
    """The array ``name`` of ``result`` linearly interpolated at ``time`` [s] (within [t[0], t[-1]])."""
    if name not in SimulationResult.array_names():
        raise ValueError(f"name must be one of {', '.join(SimulationResult.array_names())}, got {name!r}")
    t = result.t
    if len(t) < 2:
        raise ValueError(f"interpolation needs at least two output times, the result has {len(t)}")
    values = getattr(result, name)
    if len(values) != len(t):
        raise ValueError(f"{name} has no row per output time in this result (it has {len(values)} rows)")
    if not t[0] <= time <= t[-1]:
        raise ValueError(f"time must lie in [{t[0]}, {t[-1]}] s, got {time}")
    i = int(np.clip(np.searchsorted(t, time) - 1, 0, len(t) - 2))
    w = (time - t[i]) / (t[i + 1] - t[i])
    return np.asarray((1 - w) * values[i] + w * values[i + 1])
