"""Figures of the Monte Carlo study of Theorems 7 and 8 (:mod:`vcpflight.experiments.basin`).

In the style of :mod:`vcpflight.plots` (same rc settings and sizes; :func:`vcpflight.plots.save`
writes PNG and PDF). Each function takes basin tables (NumPy structured arrays with the columns
of :data:`vcpflight.experiments.basin.COLUMNS`) or Trajectories and returns a figure.

- :func:`settle_time_vs_tilt`: settle time against the initial tilt (log y), and against the
  initial angular distance from the inverted attitude (log-log), which shows the escape time
  ln(1 / delta) / lambda from the unstable set M_inv.
- :func:`outcome_sphere`: the initial thrust axes R(0) e3 on two Lambert azimuthal equal-area
  discs (upper hemisphere seen from +z, lower from -z; equal areas, so a uniform sample looks
  uniform), coloured by settle time, with every run that did not end upright marked.
- :func:`slow_cases`: the tilt history of the slowest runs, and their distance from the
  inverted attitude on a log scale against the unstable eigenvalue of the linearisation (29).
- :func:`escape_time`: settle time of runs started at rest pi - delta from the inverted attitude
  against delta (log x): a straight line of slope ln(10) / lambda per decade.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..._core import SimulationResult
from ...plots import DOUBLE, SINGLE, STYLE, save

__all__ = [
    "basin_figures",
    "escape_time",
    "lambert_disc",
    "outcome_sphere",
    "settle_time_vs_tilt",
    "slow_cases",
]

OUTCOME_STYLE = {  # marker, colour, label for the runs that did not end upright
    "INVERTED": ("^", "k", "INVERTED"),
    "NOT_SETTLED": ("x", "tab:red", "NOT_SETTLED"),
    "FAILED": ("s", "tab:purple", "FAILED"),
}
CONTROLLER_COLOR = {"pfl": "tab:green", "adaptive": "tab:blue"}


def lambert_disc(axis: np.ndarray, lower: bool) -> np.ndarray:
    """Lambert azimuthal equal-area coordinates of unit vectors (n, 3), centred at +z (lower=False)
    or -z (lower=True, seen from below, so x is mirrored): radius 2 sin(theta / 2) with theta the
    angle from the centre; a hemisphere maps onto the disc of radius sqrt(2)."""
    axis = np.asarray(axis, float).reshape(-1, 3)
    z = -axis[:, 2] if lower else axis[:, 2]
    scale = np.sqrt(2.0 / np.maximum(1.0 + z, 1e-300))
    x = -axis[:, 0] if lower else axis[:, 0]
    return np.stack([scale * x, scale * axis[:, 1]], axis=1)


def _label(name: str, table: np.ndarray) -> str:
    up = np.mean(table["outcome"] == "UPRIGHT") if len(table) else math.nan
    return f"{name} (n = {len(table)}, {100 * up:.2f}% upright)"


def settle_time_vs_tilt(tables: Mapping[str, np.ndarray]):
    """Settle time against the initial tilt (log y) and against 180 deg - tilt0 (log-log), one
    colour per study (e.g. {"pfl": table, "adaptive": table}); runs that did not settle are drawn
    at the top edge with the outcome's marker."""
    with plt.rc_context(STYLE):
        fig, (ax, ax2) = plt.subplots(1, 2, figsize=(DOUBLE, SINGLE * 0.8), layout="constrained")
        top = (
            max(
                [
                    float(np.nanmax(t["settle_time_s"]))
                    for t in tables.values()
                    if np.any(np.isfinite(t["settle_time_s"]))
                ]
                + [1.0]
            )
            * 1.5
        )
        for name, t in tables.items():
            color = CONTROLLER_COLOR.get(name, None)
            ok = t["outcome"] == "UPRIGHT"
            settle = t["settle_time_s"][ok]
            shown = np.maximum(settle, 1e-2)  # a run already settled at t = 0 sits on the bottom edge
            ax.scatter(t["tilt0_deg"][ok], shown, s=3, alpha=0.5, color=color, lw=0, label=_label(name, t))
            ax2.scatter(
                np.maximum(180.0 - t["tilt0_deg"][ok], 1e-6), shown, s=3, alpha=0.5, color=color, lw=0
            )
            for outcome, (marker, c, label) in OUTCOME_STYLE.items():
                sel = t["outcome"] == outcome
                if np.any(sel):
                    ax.scatter(
                        t["tilt0_deg"][sel],
                        np.full(sel.sum(), top),
                        marker=marker,
                        color=c,
                        s=12,
                        label=f"{label} ({name}, {sel.sum()})",
                    )
                    ax2.scatter(
                        np.maximum(180.0 - t["tilt0_deg"][sel], 1e-6),
                        np.full(sel.sum(), top),
                        marker=marker,
                        color=c,
                        s=12,
                    )
        for a in (ax, ax2):
            a.set_yscale("log")
            a.set_ylabel("settle time [s] (tilt < 1 deg after)")
        ax.set_xlabel("initial tilt [deg]")
        ax.set_xlim(0, 180)
        ax.set_title("Settle time against the initial tilt")
        ax.legend(loc="lower right", markerscale=3)
        ax2.set_xscale("log")
        ax2.set_xlabel("180 deg - initial tilt [deg]")
        ax2.set_title("Against the distance from the inverted attitude")
        return fig


def outcome_sphere(table: np.ndarray, title: str = ""):
    """The initial thrust axes R(0) e3 on two Lambert azimuthal equal-area discs (upper hemisphere
    from +z, lower from -z, its centre the inverted attitude), coloured by settle time; runs that
    did not end upright are marked by outcome."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(DOUBLE, SINGLE * 1.05), layout="constrained")
        axis = np.stack([table["axis0_x"], table["axis0_y"], table["axis0_z"]], axis=1)
        settle = table["settle_time_s"]
        finite = settle[np.isfinite(settle)]
        vmin, vmax = (float(np.min(finite)), float(np.max(finite))) if len(finite) else (0.0, 1.0)
        sc = None
        for ax, lower in zip(axes, (False, True)):
            hemi = axis[:, 2] < 0 if lower else axis[:, 2] >= 0
            xy = lambert_disc(axis[hemi], lower)
            ok = table["outcome"][hemi] == "UPRIGHT"
            sc = ax.scatter(
                xy[ok, 0], xy[ok, 1], c=settle[hemi][ok], s=4, cmap="viridis", vmin=vmin, vmax=vmax, lw=0
            )
            for outcome, (marker, c, label) in OUTCOME_STYLE.items():
                sel = table["outcome"][hemi] == outcome
                if np.any(sel):
                    ax.scatter(
                        xy[sel, 0], xy[sel, 1], marker=marker, color=c, s=14, label=f"{label} ({sel.sum()})"
                    )
            for tilt in (30, 60, 90) if not lower else (90, 120, 150, 170):
                theta = math.radians(180 - tilt if lower else tilt)
                ax.add_patch(
                    plt.Circle((0, 0), 2 * math.sin(theta / 2), fill=False, color="0.6", lw=0.5, ls=":")
                )
                ax.annotate(
                    f"{tilt}",
                    (2 * math.sin(theta / 2) * 0.707, 2 * math.sin(theta / 2) * 0.707),
                    color="0.4",
                    fontsize=6,
                )
            ax.set_aspect("equal")
            ax.set_xlim(-1.5, 1.5)
            ax.set_ylim(-1.5, 1.5)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.grid(False)
            ax.set_title(
                "tilt0 > 90 deg, seen from -z (centre: inverted)"
                if lower
                else "tilt0 < 90 deg, seen from +z (centre: upright)"
            )
            if any(np.any(table["outcome"][hemi] == o) for o in OUTCOME_STYLE):
                ax.legend(loc="lower left")
        fig.colorbar(sc, ax=axes, shrink=0.8, label="settle time [s]")
        fig.suptitle(title or "Outcome over the initial thrust axes R(0) e3 (Lambert equal-area)")
        return fig


def slow_cases(trajs: Mapping[str, SimulationResult], escape_rate: float | None = None, title: str = ""):
    """Runs ({label: SimulationResult}, e.g. the slowest from basin.replay): the tilt, the angular
    distance from the inverted attitude on a log scale (with escape_rate lambda [1/s], the unstable
    eigenvalue of (29), the line delta0 exp(lambda t) from each run that starts within 10 deg of the
    inverted attitude), and the estimate b_hat / b_w (constant 1 for PFL)."""
    with plt.rc_context(STYLE):
        fig, (ax, ax2, ax3) = plt.subplots(1, 3, figsize=(DOUBLE, SINGLE * 0.75), layout="constrained")
        cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        t_end = 1.0
        for k, (label, tr) in enumerate(trajs.items()):
            c = cycle[k % len(cycle)]
            tilt = np.degrees(tr.tilt)
            above = np.nonzero(tilt >= 1.0)[0]
            t_end = max(t_end, float(tr.t[above[-1]]) if len(above) else 0.0)
            ax.plot(tr.t, tilt, color=c, lw=0.5, label=f"{label}: tilt0 = {tilt[0]:.4g} deg")
            delta = np.maximum(180.0 - tilt, 1e-12)
            ax2.semilogy(tr.t, delta, color=c, lw=0.6)
            if escape_rate is not None and delta[0] < 10.0:
                t = tr.t[delta[0] * np.exp(escape_rate * tr.t) < 100.0]
                ax2.semilogy(t, delta[0] * np.exp(escape_rate * t), color=c, ls="--", lw=0.8)
            ax3.plot(tr.t, tr.b_hat / tr.meta.get("b_w_true", np.nan), color=c, lw=0.8)
        if escape_rate is not None:
            ax2.plot([], [], color="k", ls="--", lw=0.8, label=f"exp({escape_rate:.1f} t): (29)")
            ax2.legend(loc="lower right")
        ax.axhline(1.0, color="0.5", ls=":", lw=0.8)
        ax.set_xlim(0, 1.15 * t_end)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("tilt [deg]")
        ax.set_ylim(0, 180)
        ax.set_title(title or "Tilt of the slowest runs (dotted: 1 deg)")
        ax.legend(loc="upper right", fontsize=6)
        ax2.set_xlabel("t [s]")
        ax2.set_ylabel("180 deg - tilt [deg]")
        ax2.set_xlim(0, min(3.0, 1.15 * t_end))
        ax2.set_title("Distance from the inverted attitude")
        ax3.axhline(1.0, color="k", ls="--", lw=0.6)
        ax3.set_xlim(0, 1.15 * t_end)
        ax3.set_xlabel("t [s]")
        ax3.set_ylabel(r"$\hat b_w / b_w$")
        ax3.set_title("Drag estimate (31)")
        return fig


def escape_time(tables: Mapping[str, np.ndarray], escape_rate: float | None = None):
    """Settle time of runs from rest at pi - delta from the inverted attitude (basin.near_inverted
    tables, one per controller) against delta (log x), with the slope ln(10) / lambda per decade
    predicted by the unstable eigenvalue lambda of (29)."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(SINGLE, SINGLE * 0.8), layout="constrained")
        for name, t in tables.items():
            up = t[t["outcome"] == "UPRIGHT"]
            delta = np.radians(180.0 - up["tilt0_deg"])
            ax.semilogx(delta, up["settle_time_s"], "o-", ms=3, color=CONTROLLER_COLOR.get(name), label=name)
            if escape_rate is not None and len(up):
                ref = up["settle_time_s"][-1] + np.log(delta[-1] / delta) / escape_rate
                ax.semilogx(delta, ref, ls="--", lw=0.8, color="k")
        if escape_rate is not None:
            ax.plot(
                [],
                [],
                ls="--",
                lw=0.8,
                color="k",
                label=f"slope ln(10)/lambda = {math.log(10) / escape_rate:.3f} s/decade",
            )
        ax.set_xlabel("initial distance from the inverted attitude delta [rad]")
        ax.set_ylabel("settle time [s]")
        ax.set_title("Nearer M_inv (22): slower by ln(1/delta)/lambda")
        ax.legend()
        return fig


def basin_figures(results: Mapping[str, object], out_dir: str | Path, n_slow: int = 5) -> dict[str, Path]:
    """Every figure of the study ({name: BasinResult}, e.g. one per controller), written to out_dir
    (PNG + PDF): settle_time_vs_tilt, escape_time (from basin.near_inverted runs),
    outcome_sphere_<name> and slow_cases_<name> (the n_slow slowest UPRIGHT runs replayed)."""
    from .escape import inverted_escape_rate, near_inverted
    from .statistics import slowest
    from .trajectories import replay

    out = Path(out_dir)
    paths: dict[str, Path] = {}
    paths.update(
        save(settle_time_vs_tilt({name: r.table for name, r in results.items()}), out, "settle_time_vs_tilt")
    )
    first = next(iter(results.values()))
    rate = inverted_escape_rate(first.config)
    near = {name: near_inverted(r.config) for name, r in results.items()}
    paths.update(save(escape_time(near, rate), out, "escape_time"))
    for name, r in results.items():
        paths.update(
            save(
                outcome_sphere(r.table, title=f"{name}: outcome over the initial thrust axes R(0) e3"),
                out,
                f"outcome_sphere_{name}",
            )
        )
        slow = slowest(r.table, n_slow)
        if len(slow):
            trajs = {f"sample {int(i)}": replay(r.config, int(i)) for i in slow["index"]}
            paths.update(
                save(slow_cases(trajs, rate, title=f"{name}: the slowest runs"), out, f"slow_cases_{name}")
            )
    return paths
