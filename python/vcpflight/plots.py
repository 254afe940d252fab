"""Figures for papers: the Lissajous run's Fig. 2 and the plots a reader needs to judge it.

All functions take :class:`~vcpflight.SimulationResult` objects and return Matplotlib
figures; :func:`save` writes a figure as PNG (300 dpi) and PDF (vector). The module leaves
the backend alone (the command line selects Agg; a notebook shows the figures inline).
Colours follow the paper's Fig. 2: reference red, k_c = 0 green, k_c = 3 blue.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ._core import SimulationResult
from .experiments.checkpoint import atomic_output

__all__ = [
    "fig2a_3d",
    "fig2b_xy",
    "fig2c_b_hat",
    "inputs",
    "lissajous_figures",
    "lyapunov",
    "save",
    "tilt",
    "tracking_error",
]

STYLE = {
    "font.size": 8,
    "axes.labelsize": 8,
    "axes.titlesize": 8,
    "legend.fontsize": 7,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "lines.linewidth": 1.0,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "savefig.bbox": "tight",
}
REF_COLOR = "tab:red"
SINGLE = 3.5  # one column [in]
DOUBLE = 7.0  # two columns [in]


def run_color(k_c: float) -> str:
    """The paper's colours: green for k_c = 0, blue for k_c = 3, others from a cycle."""
    known = {0.0: "tab:green", 3.0: "tab:blue"}
    if k_c in known:
        return known[k_c]
    cycle = ["tab:purple", "tab:orange", "tab:brown", "tab:cyan", "tab:olive"]
    return cycle[int(abs(hash(k_c))) % len(cycle)]


def _label(traj: SimulationResult) -> str:
    return f"$k_c = {traj.meta.get('k_c', float('nan')):g}$"


def save(fig: plt.Figure, out_dir: Path, name: str) -> dict[str, Path]:
    """Write ``name``.png (300 dpi) and ``name``.pdf into out_dir and close the figure."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {}
    for ext, kw in (("png", {"dpi": 300}), ("pdf", {})):
        p = out_dir / f"{name}.{ext}"
        with atomic_output(p) as tmp:  # a figure that exists is complete
            fig.savefig(tmp, **kw)
        paths[f"{name}.{ext}"] = p
    plt.close(fig)
    return paths


def fig2a_3d(
    traj: SimulationResult, glyph_time: float = 0.5, glyph_every: float = 0.05, glyph_scale: float = 1.0
):
    """Fig. 2(a): reference, VCP and CoM paths in 3D with body glyphs over [0, glyph_time] s.

    A glyph is the body z axis from the CoM to the VCP (length gamma l) with the wing bar
    (along body y, length 2 l) at the centre of pressure, drawn to scale x glyph_scale.
    """
    with plt.rc_context(STYLE):
        fig = plt.figure(figsize=(SINGLE * 1.3, SINGLE * 1.2))
        ax = fig.add_subplot(projection="3d")
        ax.plot(*traj.phi.T, color=REF_COLOR, label="reference")
        ax.plot(*traj.eta1.T, color=run_color(traj.meta.get("k_c", 3.0)), label=f"VCP ({_label(traj)})")
        ax.plot(*traj.r.T, color=run_color(traj.meta.get("k_c", 3.0)), ls=":", label="CoM")
        eta1 = traj.eta1
        l_cop = np.linalg.norm(eta1[0] - traj.r[0]) / (1 + traj.meta.get("alpha", 3.0))
        for i in np.nonzero(traj.t <= glyph_time)[0][
            :: max(1, int(round(glyph_every / max(traj.t[1] - traj.t[0], 1e-12))))
        ]:
            com, R = traj.r[i], traj.R[i]
            top = com + glyph_scale * (eta1[i] - com)
            cop = com + glyph_scale * l_cop * R[:, 2]
            wing = glyph_scale * l_cop * R[:, 1]
            ax.plot(*np.stack([com, top]).T, color="0.35", lw=0.7)
            ax.plot(*np.stack([cop - wing, cop + wing]).T, color="k", lw=1.2)
            ax.scatter(*com, color="tab:red", s=3)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(f"Fig. 2(a): t < {traj.t[-1]:g} s, glyphs for t < {glyph_time:g} s")
        ax.legend(loc="upper left")
        return fig


def fig2b_xy(trajs: Mapping[float, SimulationResult]):
    """Fig. 2(b): the VCP in the (x, y) plane with the reference, one curve per k_c."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(SINGLE, SINGLE), layout="constrained")
        first = next(iter(trajs.values()))
        ax.plot(first.phi[:, 0], first.phi[:, 1], color=REF_COLOR, lw=1.5, label="reference")
        for k_c, tr in trajs.items():
            ax.plot(tr.eta1[:, 0], tr.eta1[:, 1], color=run_color(k_c), lw=0.8, label=f"VCP, {_label(tr)}")
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title("Fig. 2(b): VCP trajectory in (x, y)")
        ax.legend()
        return fig


def fig2c_b_hat(trajs: Mapping[float, SimulationResult]):
    """Fig. 2(c): the estimate b_hat(t) for each k_c, the true b_w, I_b; and the relative error."""
    with plt.rc_context(STYLE):
        fig, (ax, ax2) = plt.subplots(2, 1, figsize=(SINGLE, SINGLE * 1.2), sharex=True, layout="constrained")
        first = next(iter(trajs.values()))
        b_true = first.meta.get("b_w_true")
        for k_c, tr in trajs.items():
            ax.plot(tr.t, tr.b_hat * 1e4, color=run_color(k_c), label=_label(tr))
            ax2.semilogy(
                tr.t, np.abs(tr.b_hat - b_true) / b_true + 1e-16, color=run_color(k_c), label=_label(tr)
            )
        if b_true is not None:
            ax.axhline(b_true * 1e4, color="k", ls="--", lw=0.8, label="true $b_w$")
        if "I_b" in first.meta:
            for b in first.meta["I_b"]:
                ax.axhline(b * 1e4, color="0.5", ls=":", lw=0.8)
        ax.set_ylabel(r"$\hat b_w$ [$10^{-4}$ N s/m]")
        ax.set_title("Fig. 2(c): parameter estimation (dotted: $I_b$)")
        ax.legend()
        ax2.axhline(2e-4, color="0.5", ls=":", lw=0.8)
        ax2.set_ylabel("relative error")
        ax2.set_xlabel("t [s]")
        return fig


def tracking_error(trajs: Mapping[float, SimulationResult]):
    """|xi1|(t) = |eta1 - phi| on a log scale."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(SINGLE, SINGLE * 0.7), layout="constrained")
        for k_c, tr in trajs.items():
            ax.semilogy(tr.t, tr.tracking_error, color=run_color(k_c), label=_label(tr))
        ax.set_xlabel("t [s]")
        ax.set_ylabel(r"$|\xi_1|$ [m]")
        ax.set_title("VCP tracking error")
        ax.legend()
        return fig


def tilt(trajs: Mapping[float, SimulationResult]):
    """The body tilt angle acos(e3 . R e3) in degrees."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(SINGLE, SINGLE * 0.7), layout="constrained")
        for k_c, tr in trajs.items():
            ax.plot(tr.t, np.degrees(tr.tilt), color=run_color(k_c), lw=0.7, label=_label(tr))
        ax.set_xlabel("t [s]")
        ax.set_ylabel("tilt [deg]")
        ax.set_ylim(0, 180)
        ax.set_title("Attitude: the body swings while the VCP tracks")
        ax.legend()
        return fig


def inputs(trajs: Mapping[float, SimulationResult]):
    """Thrust per unit mass T and the torques tau_1, tau_2, tau_3."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(
            4, 1, figsize=(DOUBLE * 0.75, DOUBLE * 0.8), sharex=True, layout="constrained"
        )
        labels = ["T [m/s$^2$]", r"$\tau_1$ [$\mu$N m]", r"$\tau_2$ [$\mu$N m]", r"$\tau_3$ [nN m]"]
        scales = [1.0, 1e6, 1e6, 1e9]
        for k_c, tr in trajs.items():
            for i, ax in enumerate(axes):
                ax.plot(tr.t, tr.u[:, i] * scales[i], color=run_color(k_c), lw=0.6, label=_label(tr))
        for ax, lab in zip(axes, labels):
            ax.set_ylabel(lab)
        axes[0].set_title("Inputs")
        axes[0].legend(loc="upper right")
        axes[-1].set_xlabel("t [s]")
        return fig


def lyapunov(trajs: Mapping[float, SimulationResult]):
    """The Lyapunov function V (23) with xi in place of eta, on a log scale."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(SINGLE, SINGLE * 0.7), layout="constrained")
        for k_c, tr in trajs.items():
            ax.semilogy(tr.t, np.maximum(tr.V, 1e-300), color=run_color(k_c), label=_label(tr))
        ax.set_xlabel("t [s]")
        ax.set_ylabel("V")
        ax.set_title("Lyapunov function (23)")
        ax.legend()
        return fig


def lissajous_figures(
    trajs: Mapping[float, SimulationResult], out_dir: str | Path, glyph_time: float = 0.5
) -> dict[str, Path]:
    """Every figure of the Lissajous experiment, written to out_dir (PNG + PDF)."""
    out = Path(out_dir)
    paths: dict[str, Path] = {}
    k_main = max(trajs)  # Fig. 2(a) shows the largest k_c (the paper: 3)
    paths.update(save(fig2a_3d(trajs[k_main], glyph_time), out, "fig2a_3d"))
    paths.update(save(fig2b_xy(trajs), out, "fig2b_xy"))
    paths.update(save(fig2c_b_hat(trajs), out, "fig2c_b_hat"))
    paths.update(save(tracking_error(trajs), out, "tracking_error"))
    paths.update(save(tilt(trajs), out, "tilt"))
    paths.update(save(inputs(trajs), out, "inputs"))
    paths.update(save(lyapunov(trajs), out, "lyapunov"))
    return paths
