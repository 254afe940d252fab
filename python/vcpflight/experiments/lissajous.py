"""The paper's section 7.2 experiment: VCP tracking of a Lissajous curve, Fig. 2.

:func:`run_lissajous` simulates the scenario for each k_c (the paper: 0 and 3) and returns
one :class:`~vcpflight.SimulationResult` per k_c; :func:`summarize` computes the numbers a
reader needs to judge a run; :func:`write_lissajous_outputs` writes the figures, the summary
table (JSON and CSV) and the trajectories (``.npz``) to a folder.

Every parameter of the scenario is a field of :class:`LissajousConfig`; the defaults are the
paper's (SI units; docs/errata.md, C1-C4, for what the paper leaves open: delta = pi/2,
b_hat(0) = the lower end of I_b).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._core import (
    Gains,
    InputLimits,
    Lissajous,
    Scenario,
    SimulationOptions,
    SimulationResult,
    Simulator,
    State,
    VcpController,
    VehicleParams,
    axis_angle,
    settle_time,
)

__all__ = [
    "LissajousConfig",
    "run_lissajous",
    "save_trajectory",
    "summarize",
    "trajectory_file_name",
    "write_lissajous_outputs",
]

PLANTS = {"robobee": VehicleParams.robobee, "fuller2014": VehicleParams.fuller2014}


def rotation_axis_angle_deg(R: Any) -> tuple[tuple[float, float, float], float]:
    """The unit axis and the angle [deg] in [0, 180) of a rotation matrix (not a half turn), rounded to
    12 significant digits so that a rotation built as axis_angle(axis, radians(deg)) with short decimal
    numbers gives them back exactly."""
    R = np.asarray(R, dtype=float)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = float(np.linalg.norm(w))
    angle = math.atan2(s / 2, (np.trace(R) - 1) / 2)
    if not (s > 0):
        return (1.0, 0.0, 0.0), 0.0
    axis = tuple(float(f"{c:.12g}") + 0.0 for c in w / s)
    return axis, float(f"{math.degrees(angle):.12g}")


# The paper's scenario (scenarios.hpp, Scenario::paper = PaperScenario::make): every default of
# LissajousConfig below is read from it, so the numbers of section 7.2 are written once, in C++.
_PAPER = Scenario.paper(0.0)
_PAPER_TILT0_AXIS, _PAPER_TILT0_DEG = rotation_axis_angle_deg(_PAPER.x0.R)


@dataclass
class LissajousConfig:
    """Every parameter of the Lissajous experiment (SI units; defaults: the paper's section 7.2,
    read from :meth:`vcpflight.Scenario.paper`)."""

    k_c_values: Sequence[float] = (0.0, 3.0)  #: eigenvalue shifts k_c [1/s], one run each (the paper's two)
    controller: str = _PAPER.kind.name  #: "adaptive" ((33) with (31)) or "pfl" ((33) with b_w known)
    plant: str = "robobee"  #: "robobee" or "fuller2014" (VehicleParams presets; the paper's is robobee)
    # reference (35)-(37)
    r_d: float = float(_PAPER.reference.amplitude[0])  #: amplitude [m]
    a: float = float(_PAPER.reference.multiple[0])  #: x frequency multiple [-]
    b: float = float(_PAPER.reference.multiple[1])  #: y frequency multiple [-]
    period: float = _PAPER.reference.period  #: T_period [s]
    delta: float = float(
        _PAPER.reference.phase[0]
    )  #: x phase [rad] (not in the paper; the authors' code's value)
    z: float = float(_PAPER.reference.centre[2])  #: height [m]
    # gains
    alpha: float = _PAPER.gains.alpha  #: VCP gain [-]
    Gamma: float = _PAPER.gains.Gamma  #: adaptation gain [kg^2] (0.3 in mg-m-s)
    k_w: float = _PAPER.gains.k_w  #: yaw damping [N m s]
    b_lower_factor: float = (
        _PAPER.gains.b_lower / _PAPER.plant.b_w
    )  #: I_b lower end as a multiple of the plant's b_w
    b_upper_factor: float = (
        _PAPER.gains.b_upper / _PAPER.plant.b_w
    )  #: I_b upper end as a multiple of the plant's b_w
    b_hat0: float | None = None  #: initial estimate [N s/m]; None: the lower end of I_b (the paper's)
    # initial state
    r0: Sequence[float] = tuple(float(c) for c in _PAPER.x0.r)  #: initial CoM position [m]
    tilt0_deg: float = _PAPER_TILT0_DEG  #: initial rotation angle [deg] ...
    tilt0_axis: Sequence[float] = _PAPER_TILT0_AXIS  #: ... about this axis
    # integration
    t_final: float = _PAPER.options.t_final  #: [s]
    output_dt: float = _PAPER.options.output_dt  #: output spacing [s]
    rtol: float = _PAPER.options.rtol
    atol: float = _PAPER.options.atol
    method: str = _PAPER.options.method.name  #: "adams" or "bdf"
    mode: str = _PAPER.options.mode.name  #: "continuous" or "sampled"
    sample_rate: float = _PAPER.options.sample_rate  #: controller rate in sampled mode [Hz]
    # actuator limits (none in the paper; the authors' code: T in [0, 40], |tau_1,2| <= 2e-6)
    thrust_min: float = _PAPER.options.limits.thrust_min  #: [m/s^2]
    thrust_max: float = _PAPER.options.limits.thrust_max  #: [m/s^2]
    torque_max: float = _PAPER.options.limits.torque_max  #: bound on |tau_1|, |tau_2| [N m]
    yaw_torque_max: float = _PAPER.options.limits.yaw_torque_max  #: bound on |tau_3| [N m]
    glyph_time: float = 0.5  #: Fig. 2(a): body glyphs drawn over [0, glyph_time] s
    extra: dict[str, Any] = field(default_factory=dict)  #: free-form notes saved with the results

    def plant_params(self) -> VehicleParams:
        if self.plant not in PLANTS:
            raise ValueError(f"plant must be one of {sorted(PLANTS)}, got {self.plant!r}")
        return PLANTS[self.plant]()

    def gains(self, k_c: float) -> Gains:
        b_w = self.plant_params().b_w
        return Gains(
            alpha=self.alpha,
            k_c=k_c,
            k_w=self.k_w,
            Gamma=self.Gamma,
            b_lower=self.b_lower_factor * b_w,
            b_upper=self.b_upper_factor * b_w,
        )

    def reference(self) -> Lissajous:
        return Lissajous(r_d=self.r_d, a=self.a, b=self.b, period=self.period, delta=self.delta, z=self.z)

    def options(self) -> SimulationOptions:
        return SimulationOptions(
            t_final=self.t_final,
            output_dt=self.output_dt,
            rtol=self.rtol,
            atol=self.atol,
            method=self.method,
            mode=self.mode,
            sample_rate=self.sample_rate,
            limits=InputLimits(
                thrust_min=self.thrust_min,
                thrust_max=self.thrust_max,
                torque_max=self.torque_max,
                yaw_torque_max=self.yaw_torque_max,
            ),
        )

    def initial_state(self) -> State:
        return State(r=self.r0, R=axis_angle(self.tilt0_axis, math.radians(self.tilt0_deg)))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["k_c_values"] = list(self.k_c_values)
        d["r0"] = list(self.r0)
        d["tilt0_axis"] = list(self.tilt0_axis)
        return d


def run_lissajous(
    config: LissajousConfig | None = None, on_result: Callable[[float, SimulationResult], Any] | None = None
) -> dict[float, SimulationResult]:
    """Simulate the scenario for each k_c of ``config``; returns {k_c: SimulationResult}.

    A run that fails (integrator failure, divergence) is returned like the others, with
    ``success`` False and what it computed up to the failure. ``on_result(k_c, trajectory)`` is
    called as each run finishes (e.g. :func:`save_trajectory`, so that an interrupted command keeps
    the runs it finished).
    """
    config = config or LissajousConfig()
    plant = config.plant_params()
    out: dict[float, SimulationResult] = {}
    for k_c in config.k_c_values:
        gains = config.gains(float(k_c))
        controller = VcpController(plant, gains)
        sim = Simulator(plant, controller, config.controller, config.reference(), config.options())
        b_hat0 = gains.b_lower if config.b_hat0 is None else config.b_hat0
        res = sim.run(config.initial_state(), b_hat0)
        meta = {
            "k_c": float(k_c),
            "alpha": config.alpha,
            "controller": config.controller,
            "k_p": controller.k_p,
            "k_p_bound": controller.k_p_bound,
            "b_w_true": plant.b_w,
            "I_b": list(gains.I_b),
            "b_hat0": b_hat0,
            "plant": repr(plant),
            "gains": repr(gains),
            "reference": repr(config.reference()),
            "options": repr(config.options()),
        }
        out[float(k_c)] = res.with_meta(meta)
        if on_result is not None:
            on_result(float(k_c), out[float(k_c)])
    return out


def trajectory_file_name(k_c: float) -> str:
    """The file of the run with this k_c: ``trajectory_kc<k_c>.npz``."""
    return f"trajectory_kc{k_c:g}.npz"


def save_trajectory(out_dir: str | Path, k_c: float, traj: SimulationResult) -> Path:
    """Write one run to ``out_dir/trajectory_kc<k_c>.npz``, atomically (complete or absent)."""
    from .checkpoint import atomic_output

    path = Path(out_dir) / trajectory_file_name(k_c)
    with atomic_output(path) as tmp:
        traj.save_npz(tmp)
    return path


def _window_max(traj: SimulationResult, values: np.ndarray, start: float) -> float:
    sel = traj.t >= start
    return float(np.max(values[sel])) if np.any(sel) else float("nan")


def summarize(traj: SimulationResult) -> dict[str, Any]:
    """The numbers a reader needs to judge one run (SI units unless the key says otherwise).

    ``ultimate_tracking_error_m`` is the largest |xi1| over the last 2 s of the run (the last
    20% for runs shorter than 10 s); ``settling_time_1mm_s`` is the first time after which
    |xi1| stays below 1 mm (NaN if it never does); the relative errors of b_hat are against
    the plant's b_w.
    """
    e = traj.tracking_error
    t_f = float(traj.t[-1])
    window = 2.0 if t_f >= 10.0 else 0.2 * t_f
    b_true = traj.meta.get("b_w_true", float("nan"))

    def b_rel(at: float) -> float:
        if at > t_f:
            return float("nan")
        return float(abs(traj.at(at, "b_hat") - b_true) / b_true)

    settle = settle_time(traj.t, e, 1e-3)  # the batch runner's settle rule (metrics.hpp)
    tau = np.abs(traj.u[:, 1:])
    return {
        "k_c": traj.meta.get("k_c", float("nan")),
        "success": traj.success,
        "message": traj.message,
        "t_end_s": traj.t_end,
        "final_tracking_error_m": float(e[-1]),
        "ultimate_tracking_error_m": _window_max(traj, e, t_f - window),
        "settling_time_1mm_s": settle,
        "b_hat_final": float(traj.b_hat[-1]),
        "b_hat_rel_error_0p5s": b_rel(0.5),
        "b_hat_rel_error_2s": b_rel(2.0),
        "b_hat_rel_error_final": float(abs(traj.b_hat[-1] - b_true) / b_true),
        "max_tilt_deg": float(np.degrees(np.max(traj.tilt))),
        "peak_thrust_m_s2": float(np.max(traj.u[:, 0])),
        "min_thrust_m_s2": float(np.min(traj.u[:, 0])),
        "peak_tau1_Nm": float(np.max(tau[:, 0])),
        "peak_tau2_Nm": float(np.max(tau[:, 1])),
        "peak_tau3_Nm": float(np.max(tau[:, 2])),
        "max_omega_rad_s": float(np.max(np.linalg.norm(traj.omega, axis=1))),
        "steps": int(traj.stats.get("steps", 0)),
        "rhs_evaluations": int(traj.stats.get("rhs_evaluations", 0)),
        "wall_time_s": float(traj.stats.get("wall_time", float("nan"))),
    }


def format_summary(rows: Sequence[dict[str, Any]]) -> str:
    """A fixed-width text table of summaries (one column per run)."""
    keys = [k for k in rows[0] if k != "message"]
    width = max(len(k) for k in keys)
    lines = ["".ljust(width) + "".join(f"{'k_c = ' + format(r['k_c'], 'g'):>16}" for r in rows)]
    for k in keys[1:]:
        cells = []
        for r in rows:
            v = r[k]
            cells.append(f"{v:>16.4g}" if isinstance(v, float) else f"{v!s:>16}")
        lines.append(k.ljust(width) + "".join(cells))
    for r in rows:
        if r["message"]:
            lines.append(f"k_c = {r['k_c']:g}: {r['message']}")
    return "\n".join(lines)


def write_lissajous_outputs(
    results: dict[float, SimulationResult],
    config: LissajousConfig,
    out_dir: str | Path,
    plots: bool = True,
    trajectories: bool = True,
) -> dict[str, Path]:
    """Write summary.json, summary.csv, config.json, one trajectory_kc<k>.npz per run (unless
    ``trajectories`` is False: already written by :func:`save_trajectory`) and, if ``plots``, the
    figures (PNG and PDF) and the 3D replay ``replay.html`` to ``out_dir``; returns {name: path}.
    Tables are written atomically."""
    from .checkpoint import atomic_output, atomic_write_text

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = [summarize(t) for t in results.values()]
    paths: dict[str, Path] = {}
    paths["summary.json"] = out / "summary.json"
    atomic_write_text(paths["summary.json"], json.dumps(rows, indent=2))
    paths["summary.csv"] = out / "summary.csv"
    with atomic_output(paths["summary.csv"]) as tmp, tmp.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    paths["config.json"] = out / "config.json"
    atomic_write_text(paths["config.json"], json.dumps(config.to_dict(), indent=2))
    for k_c, traj in results.items():
        name = trajectory_file_name(k_c)
        paths[name] = save_trajectory(out, k_c, traj) if trajectories else out / name
    if plots:
        from .. import plots as P

        paths.update(P.lissajous_figures(results, out, glyph_time=config.glyph_time))
        from ..viewer import write_replay

        paths["replay.html"] = write_replay(
            list(results.values()), out / "replay.html", title="vcpflight: Fig. 2 replay"
        )
    return paths
