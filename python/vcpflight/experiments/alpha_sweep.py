"""The authors' logged VCP tracking runs beside the printed ones: the alpha sweep.

The paper's authors published their simulation code (github.com/pathyun/robobee,
``IEEETAC_robobee_drag_control_FL_tracking.py``) with logged runs of their VCP tracking
experiment. Those runs are not the printed section 7.2 (see
:meth:`vcpflight.Scenario.authors_logged`): the feedback-linearising tracking law with b_w
known (PFL with (33), k_c = 0), Q_c = diag(400 I, 100 I), R_c = I, g = 9.80 m/s^2, and the
curve x = 0.1 sin(2 pi t + pi/2), y = 0.1 sin(2 pi (2/3) t), z = 0.30 m + l, for
alpha = 1.1, 3, 5 and 10 (13 s, Drake's fixed-step RK3 with h = 0.01 s).

:func:`run_alpha_sweep` simulates that scenario for each alpha, with the authors' curve
(``reference="authors"``) or with the printed curve (35)-(37) (``reference="paper"``: the
same controller on r_d = 0.1 m, a = 2, b = 3, T_period = 1 s, z = 0.3 m);
:func:`summarize_sweep_run` gives the numbers a reader needs; :func:`write_alpha_sweep_outputs`
writes the figures the authors plotted (CoM x(t), y(t) for every alpha; roll, pitch, yaw
and the inputs for alpha = 3), a summary (JSON, CSV) and the trajectories (``.npz``).

:func:`rk3_fixed_step` integrates a simulator's closed loop with the fixed-step explicit
third-order Runge-Kutta method of Drake's ``RungeKutta3Integrator`` (Kutta's method:
c = (0, 1/2, 1), a21 = 1/2, a31 = -1, a32 = 2, b = (1/6, 2/3, 1/6)), to compare CVODE's
answer with the authors' integrator.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._core import Lissajous, Scenario, SimulationOptions, SimulationResult, Simulator, State

__all__ = [
    "AUTHORS_ALPHAS",
    "REFERENCES",
    "alpha_sweep_figures",
    "alpha_sweep_study",
    "format_sweep_summary",
    "rk3_fixed_step",
    "roll_pitch_yaw",
    "run_alpha_sweep",
    "sweep_scenario",
    "summarize_sweep_run",
    "write_alpha_sweep_outputs",
]

#: The VCP placements alpha the authors logged (files x/yalpha{1,3,5,10}_2to3.out).
AUTHORS_ALPHAS: tuple[float, ...] = (1.1, 3.0, 5.0, 10.0)
#: "authors": their logged curve (T_period = 3 s); "paper": the printed (35)-(37).
REFERENCES: tuple[str, ...] = ("authors", "paper")


def roll_pitch_yaw(R: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [rad] of rotations in Drake's X-Y-Z convention (``RollPitchYaw``).

    R = R_z(yaw) R_y(pitch) R_x(roll), roll and yaw in (-pi, pi], pitch in [-pi/2, pi/2].

    Parameters
    ----------
    R : (3, 3) or (n, 3, 3) rotation matrices (body to world).

    Returns
    -------
    (3,) or (n, 3) array of (roll, pitch, yaw) [rad].
    """
    R = np.asarray(R, dtype=float)
    if R.shape[-2:] != (3, 3):
        raise ValueError(f"R must have shape (3, 3) or (n, 3, 3), got {R.shape}")
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    pitch = np.arctan2(-R[..., 2, 0], np.hypot(R[..., 0, 0], R[..., 1, 0]))
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def sweep_scenario(alpha: float, reference: str = "authors", r_d: float | None = None) -> Scenario:
    """The authors' logged scenario for ``alpha``, with their curve or the printed one.

    Parameters
    ----------
    alpha : VCP placement (> 0); the VCP sits (1 + alpha) l above the CoM.
    reference : "authors" (their curve) or "paper" (the printed (35)-(37): a = 2, b = 3,
        T_period = 1 s, z = 0.3 m, delta = pi/2).
    r_d : curve amplitude [m]; None: that of the authors' CoM logs for "authors" (0.1 m - 1.2 l
        for alpha = 3, else 0.1 m) and the printed 0.1 m for "paper".
    """
    if reference not in REFERENCES:
        raise ValueError(f"reference must be one of {list(REFERENCES)}, got {reference!r}")
    s = Scenario.authors_logged(alpha, r_d)
    if reference == "paper":
        s.reference = Lissajous(r_d=0.1 if r_d is None else r_d)
        s.name = "authors-logged, printed reference"
    return s


def rk3_fixed_step(sim: Simulator, x0: State, b_hat0: float, h: float, t_final: float) -> SimulationResult:
    """Integrate ``sim``'s continuous closed loop with Kutta's third-order method, fixed step h.

    The tableau is that of Drake's ``RungeKutta3Integrator`` (used in fixed-step mode by the
    authors' logged runs). The quaternion is integrated as it stands (the right-hand side
    normalises it where it is used), as in the authors' plant; for the adaptive controller,
    b_hat is projected back onto I_b after each step. The output is at every step.

    Parameters
    ----------
    sim : a Simulator (continuous mode; its options other than the mode are not used).
    x0, b_hat0 : initial state and drag estimate [N s/m].
    h : step [s], > 0, with t_final / h a whole number (to 1e-9).
    t_final : final time [s], > 0.

    Returns
    -------
    A SimulationResult sampled at 0, h, ..., t_final (``stats`` holds the number of steps and of
    right-hand-side evaluations). If the solution diverges (a non-finite value, or |r|, |v|
    or |omega| reaching ``sim.options.divergence_limit``) it stops there, with ``success``
    False and a message.
    """
    if not (math.isfinite(h) and h > 0):
        raise ValueError(f"h must be finite and > 0, got {h}")
    if not (math.isfinite(t_final) and t_final > 0):
        raise ValueError(f"t_final must be finite and > 0, got {t_final}")
    n = round(t_final / h)
    if n < 1 or abs(n * h - t_final) > 1e-9 * max(1.0, t_final):
        raise ValueError(f"t_final / h must be a whole number >= 1, got t_final = {t_final}, h = {h}")
    y = np.asarray(Simulator.pack(x0, b_hat0), dtype=float)
    ys = np.empty((n + 1, y.size))
    ys[0] = y
    limit = sim.options.divergence_limit
    b_bounds = sim.controller.gains.I_b if sim.kind == "adaptive" else None
    steps, message = n, ""
    for k in range(n):
        t = k * h
        k1 = sim.rhs(t, y)
        k2 = sim.rhs(t + 0.5 * h, y + 0.5 * h * k1)
        k3 = sim.rhs(t + h, y + h * (2.0 * k2 - k1))
        y = y + (h / 6.0) * (k1 + 4.0 * k2 + k3)
        if b_bounds is not None:  # the projection of (31), applied after the step
            y[13] = min(max(y[13], b_bounds[0]), b_bounds[1])
        if not np.all(np.isfinite(y)) or max(np.abs(y[i : i + 3]).max() for i in (0, 7, 10)) >= limit:
            steps, message = k, f"the fixed-step RK3 solution diverged at t = {(k + 1) * h:g} s (h = {h:g} s)"
            break
        ys[k + 1] = y
    t = np.arange(steps + 1) * h
    stats = {"steps": steps, "rhs_evaluations": 3 * steps}
    return _result_from_states(sim, t, ys[: steps + 1], stats, message)


def _result_from_states(
    sim: Simulator, t: np.ndarray, ys: np.ndarray, stats: dict[str, Any], message: str
) -> SimulationResult:
    n = len(t)
    arrays: dict[str, np.ndarray] = {
        "r": np.empty((n, 3)),
        "R": np.empty((n, 3, 3)),
        "v": np.empty((n, 3)),
        "omega": np.empty((n, 3)),
        "b_hat": np.empty(n),
        "u": np.empty((n, 4)),
        "phi": np.empty((n, 3)),
        "phi_dot": np.empty((n, 3)),
        "phi_ddot": np.empty((n, 3)),
        "xi": np.empty((n, 6)),
        "V": np.full(n, np.nan),  # not computed for fixed-step runs
        "quaternion_norm": np.linalg.norm(ys[:, 3:7], axis=1),
    }
    gamma_l = (1.0 + sim.controller.gains.alpha) * sim.controller.params.l
    for i in range(n):
        x, b_hat = Simulator.unpack(ys[i])
        ref = sim.reference.at(float(t[i]))
        R = np.asarray(x.R)
        omega = np.asarray(x.omega)
        arrays["r"][i], arrays["R"][i], arrays["v"][i], arrays["omega"][i] = x.r, R, x.v, omega
        arrays["b_hat"][i] = b_hat
        arrays["u"][i] = sim.control(float(t[i]), x, b_hat).u
        arrays["phi"][i], arrays["phi_dot"][i], arrays["phi_ddot"][i] = ref.phi, ref.phi_dot, ref.phi_ddot
        # (9): eta1 = r + gamma R r_w, eta2 = v + gamma R (omega x r_w), r_w = l e3
        e3 = np.array([0.0, 0.0, 1.0])
        eta1 = np.asarray(x.r) + gamma_l * R[:, 2]
        eta2 = np.asarray(x.v) + gamma_l * R @ np.cross(omega, e3)
        arrays["xi"][i] = np.concatenate([eta1 - ref.phi, eta2 - ref.phi_dot])
    arrays["t"] = np.asarray(t, dtype=float)
    return SimulationResult.from_arrays(arrays, success=not message, message=message, stats=stats)


def run_alpha_sweep(
    alphas: Sequence[float] = AUTHORS_ALPHAS,
    reference: str = "authors",
    integrator: str = "cvode",
    t_final: float | None = None,
    r_d: float | None = None,
) -> dict[float, SimulationResult]:
    """Simulate the authors' scenario for each alpha; returns {alpha: SimulationResult}.

    Parameters
    ----------
    alphas : VCP placements (each > 0).
    reference : "authors" or "paper" (see :func:`sweep_scenario`).
    integrator : "cvode" (the library's simulator, rtol 1e-8, output every 0.01 s) or "rk3"
        (:func:`rk3_fixed_step` with h = 0.01 s, as the authors' logs).
    t_final : final time [s]; None: the scenario's 13 s.
    r_d : curve amplitude [m]; None: see :func:`sweep_scenario`.
    """
    if integrator not in ("cvode", "rk3"):
        raise ValueError(f"integrator must be one of ['cvode', 'rk3'], got {integrator!r}")
    if len(alphas) == 0:
        raise ValueError("alphas must hold at least one value, got none")
    out: dict[float, SimulationResult] = {}
    for alpha in alphas:
        s = sweep_scenario(float(alpha), reference, r_d)
        if t_final is not None:  # the scenario's other options are SimulationOptions' defaults
            s.options = SimulationOptions(t_final=t_final, output_dt=s.options.output_dt)
        s.validate()
        meta = {
            "alpha": float(alpha),
            "k_c": 0.0,
            "reference_name": reference,
            "r_d": float(s.reference.amplitude[0]),
            "integrator": integrator,
            "scenario": s.name,
            "source": s.source,
            "b_w_true": s.plant.b_w,
            "plant": repr(s.plant),
            "gains": repr(s.gains),
            "reference": repr(s.reference),
            "options": repr(s.options),
        }
        if integrator == "cvode":
            traj = s.run().with_meta(meta)
        else:
            traj = rk3_fixed_step(s.simulator(), s.x0, s.b_hat0, 0.01, s.options.t_final)
            traj.meta = meta
        out[float(alpha)] = traj
    return out


def summarize_sweep_run(traj: SimulationResult, settle_time: float = 2.0) -> dict[str, Any]:
    """The numbers of one sweep run (SI units unless the key says otherwise).

    ``*_after_2s`` values are over t >= ``settle_time`` (default 2 s, after the start from a
    45 degree tilt); ``com_amplitude_*`` is half the peak-to-peak CoM motion over that window;
    ``ultimate_tracking_error_m`` is the largest |xi1| over the last 2 s.
    """
    late = traj.t >= settle_time
    last = traj.t >= traj.t[-1] - 2.0
    tilt = np.degrees(traj.tilt)
    e = traj.tracking_error
    tau = np.abs(traj.u[:, 1:])
    return {
        "alpha": traj.meta.get("alpha", float("nan")),
        "reference": traj.meta.get("reference_name", ""),
        "r_d_m": traj.meta.get("r_d", float("nan")),
        "integrator": traj.meta.get("integrator", ""),
        "success": traj.success,
        "message": traj.message,
        "t_end_s": traj.t_end,
        "max_tilt_deg": float(np.max(tilt)),
        "max_tilt_after_2s_deg": float(np.max(tilt[late])) if np.any(late) else float("nan"),
        "min_thrust_m_s2": float(np.min(traj.u[:, 0])),
        "max_thrust_m_s2": float(np.max(traj.u[:, 0])),
        "min_thrust_after_2s_m_s2": float(np.min(traj.u[late, 0])) if np.any(late) else float("nan"),
        "max_thrust_after_2s_m_s2": float(np.max(traj.u[late, 0])) if np.any(late) else float("nan"),
        "peak_tau1_Nm": float(np.max(tau[:, 0])),
        "peak_tau2_Nm": float(np.max(tau[:, 1])),
        "peak_tau3_Nm": float(np.max(tau[:, 2])),
        "com_amplitude_x_m": float(np.ptp(traj.r[late, 0]) / 2) if np.any(late) else float("nan"),
        "com_amplitude_y_m": float(np.ptp(traj.r[late, 1]) / 2) if np.any(late) else float("nan"),
        "final_tracking_error_m": float(e[-1]),
        "ultimate_tracking_error_m": float(np.max(e[last])),
        "steps": int(traj.stats.get("steps", 0)),
        "wall_time_s": float(traj.stats.get("wall_time", float("nan"))),
    }


def _difference(a: SimulationResult, b: SimulationResult) -> dict[str, float]:
    """Largest differences between two runs on the same time grid."""
    if a.t.shape != b.t.shape or np.max(np.abs(a.t - b.t)) > 1e-9:
        raise ValueError("the two runs must share their output times")
    rpy = np.abs(np.unwrap(roll_pitch_yaw(a.R), axis=0) - np.unwrap(roll_pitch_yaw(b.R), axis=0))
    return {
        "max_com_difference_m": float(np.max(np.linalg.norm(a.r - b.r, axis=1))),
        "max_attitude_difference_rad": float(np.max(rpy)),
        "max_thrust_difference_m_s2": float(np.max(np.abs(a.u[:, 0] - b.u[:, 0]))),
    }


def write_alpha_sweep_outputs(
    results: Mapping[str, Mapping[float, SimulationResult]],
    out_dir: str | Path,
    plots: bool = True,
    rk3: Mapping[str, Mapping[float, SimulationResult]] | None = None,
    focus: Mapping[str, SimulationResult] | None = None,
) -> dict[str, Path]:
    """Write the sweep's summary, trajectories and figures to ``out_dir``; returns {name: path}.

    Parameters
    ----------
    results : {reference: {alpha: SimulationResult}} from :func:`run_alpha_sweep` (CVODE).
    out_dir : folder (created).
    plots : write the figures (PNG and PDF): ``alpha_sweep_com_<reference>`` (CoM x(t), y(t)
        for every alpha), ``alpha_sweep_attitude_<reference>`` and ``alpha_sweep_inputs_<reference>``
        (roll/pitch/yaw and u of the ``focus`` run, or of alpha = 3, or the first alpha).
    rk3 : optional {reference: {alpha: SimulationResult}} of fixed-step RK3 runs of the same
        scenarios; the summary then gives their largest difference from CVODE.
    focus : optional {reference: SimulationResult} for the attitude and input figures (the authors
        plotted alpha = 3 with r_d = 0.1 m there); saved as ``trajectory_<reference>_focus.npz``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    paths: dict[str, Path] = {}
    for ref_name, runs in results.items():
        for alpha, traj in runs.items():
            row = summarize_sweep_run(traj)
            if rk3 is not None and ref_name in rk3 and alpha in rk3[ref_name]:
                row.update({f"rk3_{k}": v for k, v in _difference(traj, rk3[ref_name][alpha]).items()})
            rows.append(row)
            name = f"trajectory_{ref_name}_alpha{alpha:g}.npz"
            paths[name] = traj.save_npz(out / name)
    for ref_name, traj in (focus or {}).items():
        row = summarize_sweep_run(traj)
        row["reference"] = f"{ref_name} (attitude and input figures)"
        rows.append(row)
        paths[f"trajectory_{ref_name}_focus.npz"] = traj.save_npz(out / f"trajectory_{ref_name}_focus.npz")
    keys: list[str] = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    paths["summary.json"] = out / "summary.json"
    paths["summary.json"].write_text(json.dumps(rows, indent=2))
    paths["summary.csv"] = out / "summary.csv"
    with paths["summary.csv"].open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    if plots:
        for ref_name, runs in results.items():
            paths.update(alpha_sweep_figures(runs, out, ref_name, (focus or {}).get(ref_name)))
    return paths


def alpha_sweep_figures(
    runs: Mapping[float, SimulationResult],
    out_dir: str | Path,
    name: str,
    focus: SimulationResult | None = None,
) -> dict[str, Path]:
    """The authors' plots for one reference: CoM x(t), y(t) for every alpha; roll, pitch,
    yaw and the inputs (T [m/s^2], tau [uN m]) of ``focus`` (default: alpha = 3, or the
    first alpha)."""
    import matplotlib.pyplot as plt

    from ..plots import DOUBLE, SINGLE, STYLE, save

    out = Path(out_dir)
    paths: dict[str, Path] = {}
    colours = ["black", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown"]
    if focus is None:
        focus = runs[3.0] if 3.0 in runs else next(iter(runs.values()))
    nan = float("nan")
    focus_label = rf"$\alpha = {focus.meta.get('alpha', nan):g}$, $r_d = {focus.meta.get('r_d', nan):.4g}$ m"
    title = "authors' curve (T = 3 s)" if name == "authors" else "printed curve (35)-(37), T = 1 s"
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 1, figsize=(DOUBLE, 3.6), sharex=True)
        for i, (alpha, traj) in enumerate(runs.items()):
            for k, ax in enumerate(axes):
                ax.plot(traj.t, traj.r[:, k], color=colours[i % len(colours)], label=rf"$\alpha = {alpha:g}$")
        first = next(iter(runs.values()))
        r_d = first.meta.get("r_d", float("nan"))
        for k, ax in enumerate(axes):
            label = rf"reference ($r_d = {r_d:.4g}$ m)"
            ax.plot(first.t, first.phi[:, k], "--", color="tab:red", lw=0.7, label=label)
            ax.set_ylabel(f"CoM {'xy'[k]} [m]")
        axes[0].set_title(f"CoM position, {title}")
        axes[-1].legend(ncol=5, loc="upper center", bbox_to_anchor=(0.5, -0.3))
        axes[-1].set_xlabel("t [s]")
        paths.update(save(fig, out, f"alpha_sweep_com_{name}"))

        traj = focus
        rpy = roll_pitch_yaw(traj.R)
        fig, axes = plt.subplots(3, 1, figsize=(SINGLE, 3.6), sharex=True)
        for k, label in enumerate(("roll", "pitch", "yaw")):
            axes[k].plot(traj.t, rpy[:, k], color="tab:blue")
            axes[k].set_ylabel(f"{label} [rad]")
        axes[0].set_title(f"attitude (Drake X-Y-Z), {focus_label}, {name}")
        axes[-1].set_xlabel("t [s]")
        paths.update(save(fig, out, f"alpha_sweep_attitude_{name}"))

        fig, axes = plt.subplots(4, 1, figsize=(SINGLE, 4.4), sharex=True)
        axes[0].plot(traj.t, traj.u[:, 0], color="tab:blue")
        axes[0].set_ylabel(r"$T$ [m/s$^2$]")
        for k in range(3):
            axes[k + 1].plot(traj.t, traj.u[:, k + 1] * 1e6, color="tab:blue")
            axes[k + 1].set_ylabel(rf"$\tau_{k + 1}$ [$\mu$N m]")
        axes[0].set_title(f"inputs, {focus_label}, {name}")
        axes[-1].set_xlabel("t [s]")
        paths.update(save(fig, out, f"alpha_sweep_inputs_{name}"))
    return paths


def alpha_sweep_study(
    out_dir: str | Path,
    alphas: Sequence[float] = AUTHORS_ALPHAS,
    references: Sequence[str] = REFERENCES,
    t_final: float | None = None,
    plots: bool = True,
    rk3: bool = True,
) -> tuple[list[dict[str, Any]], dict[str, Path]]:
    """Run the sweep for each reference, write its outputs; returns (summary rows, paths).

    For each reference: one CVODE run per alpha (the authors' CoM-log amplitudes for
    "authors"), the run the authors plotted attitude and inputs for (alpha = 3 with
    r_d = 0.1 m, if 3 is swept) and, if ``rk3``, the same runs with the fixed 0.01 s RK3
    step, whose largest differences from CVODE go into the summary (``rk3_*`` keys).
    """
    results: dict[str, dict[float, SimulationResult]] = {}
    fixed: dict[str, dict[float, SimulationResult]] = {}
    focus: dict[str, SimulationResult] = {}
    for ref_name in references:
        results[ref_name] = run_alpha_sweep(alphas, ref_name, "cvode", t_final)
        if rk3:
            fixed[ref_name] = run_alpha_sweep(alphas, ref_name, "rk3", t_final)
        if 3.0 in results[ref_name] and results[ref_name][3.0].meta["r_d"] != 0.1:
            focus[ref_name] = run_alpha_sweep([3.0], ref_name, "cvode", t_final, 0.1)[3.0]
    paths = write_alpha_sweep_outputs(results, out_dir, plots=plots, rk3=fixed if rk3 else None, focus=focus)
    rows = json.loads(paths["summary.json"].read_text())
    return rows, paths


def format_sweep_summary(rows: Sequence[Mapping[str, Any]]) -> str:
    """A text table of the sweep's main numbers, one line per run."""
    head = (
        f"{'reference':<40}{'alpha':>6}{'r_d [m]':>9}{'tilt>2s':>9}{'T min':>8}{'T max':>8}"
        f"{'|xi1| last 2s':>15}"
    )
    lines = [head, f"{'':<40}{'':>6}{'':>9}{'[deg]':>9}{'[m/s2]':>8}{'[m/s2]':>8}{'[m]':>15}"]
    for r in rows:
        lines.append(
            f"{r['reference']:<40}{r['alpha']:>6g}{r['r_d_m']:>9.4g}{r['max_tilt_after_2s_deg']:>9.1f}"
            f"{r['min_thrust_m_s2']:>8.1f}{r['max_thrust_m_s2']:>8.1f}{r['ultimate_tracking_error_m']:>15.3g}"
        )
    return "\n".join(lines)
