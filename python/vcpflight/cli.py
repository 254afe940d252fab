"""The ``vcpflight`` command line.

Subcommands:

``lissajous``
    The paper's section 7.2 experiment (Fig. 2): VCP tracking of the Lissajous curve for
    each k_c, with figures, a summary table (JSON, CSV) and the trajectories (.npz).
``basin``
    Almost-global stability checked by Monte Carlo (Theorems 7 and 8): regulation runs from
    attitudes uniform on SO(3), with the outcome table (.npz, CSV, Parquet), a summary and
    figures; on the local C++ thread pool or a Dask cluster.
``alpha-sweep``
    The authors' logged VCP tracking runs (github.com/pathyun/robobee) for alpha = 1.1, 3,
    5, 10, with their curve and with the printed one: CoM, attitude and input figures, a
    summary (JSON, CSV) and the distance of CVODE's answer from a fixed 0.01 s RK3 step.
``view``
    An interactive 3D replay of saved runs (.npz) as one self-contained HTML page, or a video
    (MP4, GIF) of it.
``feasibility``
    The paper's Lissajous reference against actuator limits: what it demands, the shortest
    feasible period, and clipped closed-loop runs on the paper's and the shaped reference.
``flapping``
    Does the VCP controller fly a flapping robot? The controllers on the per-stroke
    flapping-wing plant against the averaged plant (1)-(6): hover from tilted starts,
    Lissajous tracking and a sweep over the flapping frequency, with figures and tables.
``conditions``
    The VCP controllers under real flight conditions: the realism ladder (limits, shaped
    reference, sampling, sensing and estimation, wind, model error), the robustness map over b_w
    mismatch x wind for the robust adaptive laws, and b_hat in a steady wind.
``design``
    The gain design of sections 5.1 and 7.1 for the paper's RoboBee: LQR gain, closed-loop
    eigenvalues, the Lemma 2 / Theorem 8 bound and k_p, for each k_c given.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import fields
from pathlib import Path

from . import __version__
from ._core import Gains

__all__ = ["build_parser", "main"]


def _positive_float(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _nonnegative_float(text: str) -> float:
    value = float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def _cmd_feasibility(args: argparse.Namespace) -> int:
    from ._core import InputLimits
    from .conditions import feasibility_figures, run_feasibility_study

    limits = InputLimits(thrust_min=args.thrust_min, thrust_max=args.thrust_max, torque_max=args.torque_max)
    result = run_feasibility_study(
        args.k_c,
        limits=limits,
        t_final=args.t_final,
        check_dt=args.check_dt,
        period_max=args.period_max,
        rel_tol=args.rel_tol,
        blend_time=args.blend_time,
    )
    study = result.summary
    c = study["paper_check"]
    print(
        f"paper's Lissajous: feasible={c['feasible']}, "
        f"T in [{c['thrust_min']:.3g}, {c['thrust_max']:.3g}] m/s^2, "
        f"peak |tau_1|, |tau_2| = {c['torque_peak'][0]:.3g}, {c['torque_peak'][1]:.3g} N m, "
        f"infeasible {100 * c['infeasible_fraction']:.1f}% of the horizon"
    )
    print(
        f"shortest feasible period {study['period']['value']:.4g} s; "
        f"largest feasible amplitude {study['amplitude']['value']:.4g} m"
    )
    for name, r in study["runs"].items():
        print(
            f"{name:>9}: final |xi_1| = {r['final_error']:.3g} m, "
            f"saturated {100 * r['saturated_fraction']:.1f}%, "
            f"max tilt {r['max_tilt_deg']:.0f} deg"
        )
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        path = args.out / "feasibility.json"
        path.write_text(json.dumps(study, indent=2))
        print(f"wrote {path}")
        if not args.no_plots:
            import matplotlib

            matplotlib.use("Agg")
            for p in feasibility_figures(result, args.out).values():
                print(f"wrote {p}")
    return 0


def _cmd_design(args: argparse.Namespace) -> int:
    from .design import design_report, format_design_report

    reports = []
    for k_c in args.k_c:
        gains = Gains(alpha=args.alpha, k_c=k_c)
        report = design_report(gains=gains)
        reports.append(report)
        print(format_design_report(report))
    if args.out is not None:
        from .experiments.checkpoint import atomic_write_text

        args.out.mkdir(parents=True, exist_ok=True)
        path = atomic_write_text(args.out / "design.json", json.dumps(reports, indent=2))
        print(f"wrote {path}")
    return 0


def _cmd_lissajous(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")  # files only, no screen
    from .experiments.lissajous import (
        LissajousConfig,
        format_summary,
        run_lissajous,
        save_trajectory,
        summarize,
        write_lissajous_outputs,
    )

    if args.scenario == "authors-logged":
        return _alpha_sweep(args.out, [args.alpha], ["authors"], None, args.no_plots, rk3=True)
    # every option's dest is the name of a LissajousConfig field
    names = {f.name for f in fields(LissajousConfig)}
    config = LissajousConfig(**{k: v for k, v in vars(args).items() if k in names})
    # each run's trajectory is on disk as soon as it finishes (an interrupted command keeps it)
    results = run_lissajous(config, on_result=lambda k_c, traj: save_trajectory(args.out, k_c, traj))
    print(format_summary([summarize(t) for t in results.values()]))
    paths = write_lissajous_outputs(results, config, args.out, plots=not args.no_plots, trajectories=False)
    print(f"wrote {len(paths)} files to {args.out}")
    return 0 if all(t.success for t in results.values()) else 1


def _alpha_sweep(out: Path, alphas, references, t_final, no_plots: bool, rk3: bool) -> int:
    import matplotlib

    matplotlib.use("Agg")  # files only, no screen
    from .experiments.alpha_sweep import alpha_sweep_study, format_sweep_summary

    rows, paths = alpha_sweep_study(out, alphas, references, t_final, plots=not no_plots, rk3=rk3)
    print(format_sweep_summary(rows))
    print(f"wrote {len(paths)} files to {out}")
    return 0 if all(r["success"] for r in rows) else 1


def _cmd_alpha_sweep(args: argparse.Namespace) -> int:
    return _alpha_sweep(
        args.out, args.alpha, args.reference, args.t_final, args.no_plots, rk3=not args.no_rk3
    )


def _add_alpha_sweep_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "alpha-sweep",
        help="the authors' logged tracking runs for alpha = 1.1, 3, 5, 10, with their curve and the printed one",
        description="The VCP tracking runs the paper's authors logged with their published code "
        "(github.com/pathyun/robobee): PFL with b_w known, k_c = 0, Q_c = diag(400 I, 100 I), R_c = I, g = 9.80 m/s^2, "
        "x = 0.1 sin(2 pi t + pi/2), y = 0.1 sin(2 pi (2/3) t), z = 0.30 m + l, from a 45 degree tilt, 13 s; and the "
        "same controller on the printed curve (35)-(37). Writes alpha_sweep_com_<reference> (CoM x(t), y(t) per "
        "alpha), alpha_sweep_attitude_<reference> and alpha_sweep_inputs_<reference> (alpha = 3, r_d = 0.1 m, "
        "roll/pitch/yaw in Drake's X-Y-Z convention, T [m/s^2], tau [uN m]) as PNG and PDF, summary.json/.csv and "
        "trajectory_*.npz to --out. SI units.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--out", type=Path, default=Path("results/alpha_sweep"), help="output folder")
    p.add_argument(
        "--alpha",
        type=_positive_float,
        nargs="+",
        default=[1.1, 3.0, 5.0, 10.0],
        help="VCP placements alpha [-], one run each",
    )
    p.add_argument(
        "--reference",
        choices=["authors", "paper"],
        nargs="+",
        default=["authors", "paper"],
        help="authors: their curve (T_period = 3 s); paper: the printed (35)-(37) (T_period = 1 s)",
    )
    p.add_argument(
        "--t-final", type=_positive_float, default=None, help="duration [s] (default: 13, as logged)"
    )
    p.add_argument("--no-plots", action="store_true", help="write the tables and trajectories only")
    p.add_argument("--no-rk3", action="store_true", help="skip the fixed 0.01 s RK3 runs compared with CVODE")
    p.set_defaults(func=_cmd_alpha_sweep)


def _int_at_least(lower: int):
    """An argparse type: an integer >= lower."""

    def parse(text: str) -> int:
        value = int(text)
        if value < lower:
            raise argparse.ArgumentTypeError(f"must be an integer >= {lower}, got {text}")
        return value

    parse.__name__ = f"integer >= {lower}"
    return parse


def _cmd_basin(args: argparse.Namespace) -> int:
    from .experiments.basin import BasinConfig, run_basin

    names = {f.name for f in fields(BasinConfig)}
    config = BasinConfig(**{k: v for k, v in vars(args).items() if k in names})
    config.runner()  # bad parameters fail here, before any cluster is contacted
    result = run_basin(
        config, client=args.scheduler, progress=not args.no_progress, out_dir=args.out, resume=args.resume
    )
    print(result.format_summary())
    paths = result.save(args.out)
    if not args.no_plots:
        import matplotlib

        matplotlib.use("Agg")  # files only, no screen
        from .basin_plots import basin_figures

        paths.update(basin_figures({config.controller: result}, args.out))
    print(f"wrote {len(paths)} files to {args.out}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")  # files only, no screen
    from .experiments.compare import CompareConfig, format_summary, run_compare, write_compare_outputs
    from .user_module import load_user_controller

    names = {f.name for f in fields(CompareConfig)}
    values = {k: v for k, v in vars(args).items() if k in names}
    users = [load_user_controller(spec) for spec in args.controller_module or ()]
    config = CompareConfig(**{**values, "controllers": [*values["controllers"], *users]})
    config.validate()  # bad parameters fail here, before any run
    result = run_compare(config, out_dir=args.out, resume=args.resume)
    print(format_summary(result))
    paths = write_compare_outputs(result, args.out, plots=not args.no_plots)
    print(f"wrote {len(paths)} files to {args.out} ({result['wall_time']:.1f} s)")
    return 0


def _add_resume_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the study saved in --out (same options) instead of starting afresh; each "
        "finished chunk is saved there as it completes, and Ctrl-C / SIGTERM stop after saving",
    )


def _add_compare_parser(sub: argparse._SubParsersAction) -> None:
    from .experiments.compare import DEFAULT_CONTROLLERS, CompareConfig

    d = CompareConfig()
    p = sub.add_parser(
        "compare",
        help="the VCP controllers against the geometric SE(3) and RoboBee cascade baselines",
        description="Every controller on the same plant and scenarios: the paper's Lissajous run and the same "
        "curve slowed to --slow-period (CoM and regulated-point error, peak/RMS torques, yaw torque), a basin Monte Carlo over attitudes uniform on SO(3), "
        "robustness to the true b_w and mass, and the authors' actuator limits. Writes summary.json, one CSV per "
        "question, compare.npz and four figures (PNG + PDF) to --out. Controllers: vcp-adaptive, vcp-pfl (each "
        "optionally :alpha=A,k_c=K), geometric, cascade, cascade_adaptive (each optionally :drag=1, the "
        "model's drag torque fed forward); and users' own with --controller-module. "
        "SI units.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--controllers", nargs="+", default=list(DEFAULT_CONTROLLERS), help="controller specs")
    p.add_argument(
        "--tf",
        "--t-final",
        dest="t_final",
        type=_positive_float,
        default=d.t_final,
        help="length of the Lissajous runs [s]",
    )
    p.add_argument(
        "--basin-samples",
        type=_int_at_least(1),
        default=d.basin_samples,
        help="initial attitudes per controller",
    )
    p.add_argument(
        "--basin-t-final", type=_positive_float, default=d.basin_t_final, help="length of a basin run [s]"
    )
    p.add_argument("--seed", type=int, default=d.seed, help="seed of the basin's attitudes")
    p.add_argument(
        "--b-w-factors",
        nargs="+",
        type=_positive_float,
        default=list(d.b_w_factors),
        help="true b_w / model b_w",
    )
    p.add_argument(
        "--mass-factors",
        nargs="+",
        type=_positive_float,
        default=list(d.mass_factors),
        help="true m / model m",
    )
    p.add_argument(
        "--slow-period",
        type=_positive_float,
        default=d.slow_period,
        help="period of the second, gentler Lissajous curve [s]",
    )
    p.add_argument(
        "--torque-biases",
        nargs="*",
        type=float,
        default=list(d.torque_biases),
        help="sizes b of the plant's torque offset (b, -0.7 b, 0) in the robustness question [N m]",
    )
    p.add_argument(
        "--controller-module",
        action="append",
        metavar="MODULE:CLASS",
        help="a user controller (a vcpflight.Controller subclass, built as Class(model) or Class()) "
        "from path/to/file.py:Class or package.module:Class, joining the comparison (repeatable)",
    )
    p.add_argument("--out", type=Path, default=Path("results/compare"), help="output folder")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    _add_resume_option(p)
    p.set_defaults(func=_cmd_compare)


def _add_basin_parser(sub: argparse._SubParsersAction) -> None:
    from .experiments.basin import BasinConfig

    d = BasinConfig()
    p = sub.add_parser(
        "basin",
        help="almost-global stability by Monte Carlo (Theorems 7, 8): outcome table, summary, figures",
        description="Regulation of the VCP to a set point from N initial attitudes uniform on SO(3) (optionally "
        "random v, omega and b_hat(0)), by the PFL controller (15) (Theorem 7) or the adaptive controller (30)-(31) "
        "(Theorem 8). Each run is classified UPRIGHT / INVERTED / NOT_SETTLED / FAILED at t_final; writes basin.npz, "
        "basin.csv, basin.parquet (with pyarrow), summary.json, config.json and the figures to --out, and prints "
        "the counts, the fraction upright with its 95% Wilson interval, settle times and runs/s. Sample i depends "
        "only on (seed, i): the table is the same for any --threads, --chunk-size or --scheduler. SI units.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--samples", type=_int_at_least(1), default=d.samples, help="number of runs N")
    p.add_argument(
        "--tf",
        "--t-final",
        dest="t_final",
        type=_positive_float,
        default=d.t_final,
        help="duration of each run [s]",
    )
    p.add_argument(
        "--controller",
        choices=["adaptive", "pfl", "geometric", "cascade", "cascade_adaptive"],
        default=d.controller,
        help="adaptive: (30)-(31), b_w in I_b (Theorem 8); pfl: (15), b_w known (Theorem 7); the "
        "baselines geometric (Lee et al. 2010) and cascade (Ma et al. 2013), RoboBee gains, which "
        "regulate the CoM to (1 + 3) l below the set point (the --gain options and b_hat(0) do not "
        "apply to them)",
    )
    p.add_argument("--out", type=Path, default=Path("results/basin"), help="output folder")
    p.add_argument(
        "--seed", type=_int_at_least(0), default=d.seed, help="master seed of the per-sample generators"
    )
    p.add_argument(
        "--threads",
        type=_int_at_least(0),
        default=d.threads,
        help="local C++ threads (0: all cores); ignored with --scheduler (one per Dask task)",
    )
    p.add_argument(
        "--chunk-size",
        type=_int_at_least(1),
        default=d.chunk_size,
        help="sample indices per chunk (a progress step; a Dask task)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="Dask scheduler address (e.g. tcp://host:8786): run the chunks on that cluster",
    )
    p.add_argument("--no-plots", action="store_true", help="write the tables only")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_resume_option(p)
    g = p.add_argument_group("initial conditions")
    g.add_argument(
        "--v-max",
        type=_nonnegative_float,
        default=d.v_max,
        help="v(0) uniform in the ball |v| <= V_MAX [m/s]",
    )
    g.add_argument(
        "--omega-max",
        type=_nonnegative_float,
        default=d.omega_max,
        help="omega(0) uniform in the ball |omega| <= OMEGA_MAX [rad/s]",
    )
    g.add_argument("--random-b-hat", action="store_true", help="b_hat(0) uniform in I_b (adaptive) [N s/m]")
    g.add_argument(
        "--b-hat0",
        type=_positive_float,
        default=d.b_hat0,
        help="fixed b_hat(0) [N s/m] (default: the lower end of I_b)",
    )
    g.add_argument(
        "--set-point",
        type=float,
        nargs=3,
        default=list(d.set_point),
        metavar=("X", "Y", "Z"),
        help="VCP set point phi0 [m]",
    )
    g.add_argument(
        "--vcp-offset",
        type=float,
        nargs=3,
        default=list(d.vcp_offset),
        metavar=("X", "Y", "Z"),
        help="where the VCP starts relative to the set point, eta1(0) - phi0 [m]",
    )
    g = p.add_argument_group("vehicle and gains")
    g.add_argument(
        "--plant", choices=["robobee", "fuller2014"], default=d.plant, help="vehicle parameter set"
    )
    _add_gain_options(g, d)
    g.add_argument("--k-c", type=_nonnegative_float, default=d.k_c, help="eigenvalue shift k_c [1/s]")
    g = p.add_argument_group("integration")
    g.add_argument(
        "--output-dt",
        type=_positive_float,
        default=d.output_dt,
        help="output spacing [s]: settling is judged on this grid",
    )
    g.add_argument("--rtol", type=_positive_float, default=d.rtol, help="CVODE relative tolerance")
    g.add_argument(
        "--atol", type=_positive_float, default=d.atol, help="CVODE absolute tolerance (SI state units)"
    )
    g.add_argument("--method", choices=["adams", "bdf", "erk"], default=d.method, help="integrator")
    g.add_argument(
        "--max-steps", type=_int_at_least(1), default=d.max_steps, help="CVODE steps allowed between outputs"
    )
    g = p.add_argument_group("outcome criteria at t_final")
    g.add_argument(
        "--upright-tilt-deg",
        type=_positive_float,
        default=d.upright_tilt_deg,
        help="UPRIGHT: tilt below this [deg]",
    )
    g.add_argument(
        "--inverted-tilt-deg",
        type=_positive_float,
        default=d.inverted_tilt_deg,
        help="INVERTED: tilt above this [deg]",
    )
    g.add_argument(
        "--settle-tilt-deg",
        type=_positive_float,
        default=d.settle_tilt_deg,
        help="settle time: the tilt stays below this from then on [deg]",
    )
    g.add_argument(
        "--xi-tol",
        type=_positive_float,
        default=d.xi_tol,
        help="UPRIGHT/INVERTED: |xi| = |(eta1 - phi0, eta2)| below this [m, m/s]",
    )
    g.add_argument(
        "--omega-xy-tol",
        type=_positive_float,
        default=d.omega_xy_tol,
        help="UPRIGHT/INVERTED: |(omega_1, omega_2)| below this [rad/s]",
    )
    p.set_defaults(func=_cmd_basin)


def _cmd_view(args: argparse.Namespace) -> int:
    from .viewer import as_runs, write_replay, write_video

    runs = as_runs(args.runs, args.label)  # bad files fail here, before any rendering
    try:
        if args.video is not None:
            path = write_video(
                runs,
                args.video,
                speed=args.speed,
                fps=args.fps,
                t_start=args.t_start,
                t_end=args.t_end,
                body_scale=args.body_scale,
                size=tuple(args.size),
            )
            print(f"wrote {path}")
        if args.out is not None or args.video is None:
            out = (
                args.out
                if args.out is not None
                else args.runs[0].with_name(args.runs[0].stem + "_replay.html")
            )
            path = write_replay(
                runs,
                out,
                open_browser=args.open,
                speed=args.speed,
                layout=args.layout,
                body_scale=args.body_scale,
                max_frames=args.max_frames,
                max_rate=args.max_rate,
                trail=args.trail,
            )
            print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    except RuntimeError as exc:  # a missing system package (three.js, ffmpeg): one line, no traceback
        print(f"vcpflight view: error: {exc}", file=sys.stderr)
        return 2
    return 0


def _add_view_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "view",
        help="interactive 3D replay of saved runs (one self-contained HTML page), or a video of it",
        description="Replay runs saved as .npz (SimulationResult.save_npz, the experiments' trajectory files, or any "
        "file with t, r and R or q): the body to scale with its wings and axes, the CoM and VCP traces, the "
        "reference, the thrust vector, and tilt, |xi_1|, b_hat and T as synchronised plots. Writes one HTML file "
        "with three.js inlined (opens offline from file://), and with --video an MP4 (ffmpeg) or GIF.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument(
        "runs", type=Path, nargs="+", metavar="RUN.npz", help="saved runs, overlaid or side by side"
    )
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="the HTML page (default: RUN_replay.html beside the first run, unless --video is given)",
    )
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    p.add_argument(
        "--label", nargs="+", default=None, help="legend texts, one per run (default: from each file)"
    )
    p.add_argument(
        "--layout",
        choices=["overlay", "side"],
        default="overlay",
        help="all runs in one scene, or one pane per run",
    )
    p.add_argument(
        "--speed",
        type=_positive_float,
        default=0.25,
        help="playback speed: simulated seconds per second of wall clock (and of video)",
    )
    p.add_argument(
        "--body-scale",
        type=_positive_float,
        default=1.0,
        help="magnification of the airframe and wings (1: to scale)",
    )
    p.add_argument(
        "--trail",
        type=_nonnegative_float,
        default=0.0,
        help="the page's CoM and VCP traces show the last TRAIL seconds [s] (0: all)",
    )
    p.add_argument("--max-frames", type=_int_at_least(2), default=4000, help="frame budget per run")
    p.add_argument(
        "--max-rate",
        type=_positive_float,
        default=200.0,
        help="at most this many frames per simulated second [1/s]",
    )
    g = p.add_argument_group("video")
    g.add_argument(
        "--video",
        type=Path,
        default=None,
        metavar="OUT.mp4|OUT.gif",
        help="also (or only) write a video with a fixed camera and a time overlay",
    )
    g.add_argument("--fps", type=_positive_float, default=30.0, help="video frames per second")
    g.add_argument(
        "--size",
        type=_int_at_least(16),
        nargs=2,
        default=[1280, 720],
        metavar=("W", "H"),
        help="video size [px]",
    )
    g.add_argument("--t-start", type=float, default=None, help="first simulated time shown [s]")
    g.add_argument("--t-end", type=float, default=None, help="last simulated time shown [s]")
    p.set_defaults(func=_cmd_view, out_files=("out", "video"))


def _cmd_flapping(args: argparse.Namespace) -> int:
    from .experiments.flapping import (
        FlappingConfig,
        format_summary,
        run_flapping_study,
        write_flapping_outputs,
    )

    names = {f.name for f in fields(FlappingConfig)}
    config = FlappingConfig(**{k: v for k, v in vars(args).items() if k in names})
    if not args.no_plots:
        import matplotlib

        matplotlib.use("Agg")  # files only, no screen
    study = run_flapping_study(config, parts=args.parts, out_dir=args.out, resume=args.resume)
    print(format_summary(study))
    paths = write_flapping_outputs(study, args.out, plots=not args.no_plots)
    print(f"wrote {len(paths)} files to {args.out}")
    return 0


def _add_flapping_parser(sub: argparse._SubParsersAction) -> None:
    from .experiments.flapping import FlappingConfig

    d = FlappingConfig()
    p = sub.add_parser(
        "flapping",
        help="the VCP controllers on a per-stroke flapping-wing plant vs the averaged plant; frequency sweep",
        description="Flies PFL (15)/(33) and the adaptive controller (30)-(31)/(33) on the per-stroke flapping-wing "
        "RoboBee preset (two wings, quasi-steady blade elements, drive held over each stroke) and on the averaged "
        "plant (1)-(6) with the b_w identified from it: hover from tilted starts, Lissajous tracking, and a sweep "
        "over the flapping frequency (chord scaled as (f0/f)^2, so the averaged authority is the same at every f). "
        "Writes summary.json, hover/tracking/sweep.csv, trajectories_*.npz and figures (PNG, PDF) to --out.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--out", type=Path, default=Path("results/flapping"), help="output folder")
    p.add_argument("--no-plots", action="store_true", help="write the tables and trajectories only")
    p.add_argument(
        "--parts",
        nargs="+",
        choices=["hover", "tracking", "sweep"],
        default=["hover", "tracking", "sweep"],
        help="which parts of the study to run",
    )
    _add_resume_option(p)
    p.add_argument(
        "--frequency",
        dest="base_frequency",
        type=_positive_float,
        default=d.base_frequency,
        help="flapping frequency f0 of the hover and tracking runs [Hz]",
    )
    p.add_argument(
        "--frequencies",
        type=_positive_float,
        nargs="+",
        default=list(d.frequencies),
        help="frequencies of the sweep [Hz]",
    )
    p.add_argument("--sweep-controller", choices=["pfl", "adaptive"], default=d.sweep_controller)
    p.add_argument(
        "--sweep-tilt-deg",
        type=_nonnegative_float,
        default=d.sweep_tilt_deg,
        help="sweep's initial tilt [deg]",
    )
    p.add_argument(
        "--hover-tilts-deg",
        type=_nonnegative_float,
        nargs="+",
        default=list(d.hover_tilts_deg),
        help="initial tilts of the hover runs [deg]",
    )
    p.add_argument(
        "--controllers",
        choices=["pfl", "adaptive"],
        nargs="+",
        default=list(d.controllers),
        help="controllers of the hover and tracking runs",
    )
    p.add_argument(
        "--t-final", type=_positive_float, default=d.t_final, help="duration of hover and sweep runs [s]"
    )
    p.add_argument(
        "--tracking-periods",
        type=_positive_float,
        nargs="+",
        default=list(d.tracking_periods),
        help="Lissajous periods [s] (1 s: the paper's curve)",
    )
    p.add_argument(
        "--tracking-t-final", type=_positive_float, default=d.tracking_t_final, help="tracking duration [s]"
    )
    p.add_argument(
        "--sampling",
        choices=["stroke_mean", "instant"],
        default=d.sampling,
        help="the state the controller reads: the stroke mean, or the instant at stroke reversal",
    )
    p.add_argument("--alpha", type=_positive_float, default=d.alpha, help="VCP gain alpha [-]")
    p.add_argument("--k-c", type=_nonnegative_float, default=d.k_c, help="eigenvalue shift k_c [1/s]")
    p.add_argument(
        "--rtol", type=_positive_float, default=d.rtol, help="CVODE relative tolerance (per-stroke plant)"
    )
    p.set_defaults(func=_cmd_flapping)


def _cmd_conditions(args: argparse.Namespace) -> int:
    if not args.no_plots:
        import matplotlib

        matplotlib.use("Agg")  # files only, no screen
    from .experiments.real_conditions import conditions_command

    options = {
        k: v
        for k, v in vars(args).items()
        if k not in ("func", "command", "debug", "study", "out", "no_plots")
    }
    conditions_command(args.study, args.out, plots=not args.no_plots, **options)
    return 0


def _add_conditions_parser(sub: argparse._SubParsersAction) -> None:
    from .experiments.real_conditions import ADAPTATIONS, DEFAULT_FACTORS, DEFAULT_INTENSITIES, DEFAULT_LAWS

    p = sub.add_parser(
        "conditions",
        help="the VCP controller under real conditions: realism ladder, robustness map, b_hat in wind",
        description="ladder: the paper's run, then + the authors' input limits (clipped, on the paper's and on the "
        "shaped reference), + control sampled at --sample-rate, + motion capture and gyro with the MEKF, + wind "
        "(mean --wind m/s along x, turbulence --wind/2 per axis), + plant b_w and m off by --b-w-factor, "
        "--mass-factor; each rung over --seeds noise/turbulence seeds. map: success rate over plant b_w factor x "
        "wind intensity for each adaptive law, on --reference within the limits, with sensing. wind-bias: "
        "b_hat(t_final) / b_w in a steady wind on hover. Success: upright after --t-transient and RMS VCP error "
        "< 2 cm. Writes JSON, CSV, npz and figures (PNG, PDF) to --out; each finished rung / cell is saved "
        "at once (--resume). SI units (docs/conditions.md).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("study", choices=["ladder", "map", "wind-bias", "all"], help="which study to run")
    p.add_argument("--out", type=Path, default=Path("results/conditions"), help="output folder")
    p.add_argument(
        "--seeds", type=_int_at_least(1), default=20, help="noise/turbulence seeds per rung or cell"
    )
    p.add_argument("--seed", type=_int_at_least(0), default=1, help="first seed (seeds, seeds + 1, ...)")
    p.add_argument("--threads", type=_int_at_least(0), default=0, help="runs in parallel (0: all cores)")
    p.add_argument(
        "--quick",
        action="store_true",
        help="a smoke test: runs of at most 4 s, 2 seeds, a 2 x 2 map, 2 laws (overrides the size options)",
    )
    p.add_argument("--no-plots", action="store_true", help="write the tables only")
    _add_resume_option(p)
    p.add_argument("--t-final", type=_positive_float, default=10.0, help="duration of every run [s]")
    p.add_argument("--t-transient", type=_nonnegative_float, default=3.0, help="metrics after this time [s]")
    p.add_argument("--sample-rate", type=_positive_float, default=1000.0, help="controller rate [Hz]")
    p.add_argument("--wind", type=_nonnegative_float, default=0.5, help="ladder: wind intensity [m/s]")
    p.add_argument("--b-w-factor", type=_positive_float, default=2.0, help="ladder: plant b_w / model b_w")
    p.add_argument("--mass-factor", type=_positive_float, default=1.1, help="ladder: plant m / model m")
    p.add_argument(
        "--adaptation",
        choices=list(ADAPTATIONS),
        default="none",
        help="ladder: the adaptive law's modification from the sampled rung on",
    )
    p.add_argument("--reference", choices=["shaped", "hover"], default="shaped", help="map: the reference")
    p.add_argument(
        "--factors",
        type=_positive_float,
        nargs="+",
        default=list(DEFAULT_FACTORS),
        help="map: plant b_w / model b_w",
    )
    p.add_argument(
        "--intensities",
        type=_nonnegative_float,
        nargs="+",
        default=list(DEFAULT_INTENSITIES),
        help="map: wind intensities [m/s]",
    )
    p.add_argument(
        "--laws",
        choices=list(ADAPTATIONS),
        nargs="+",
        default=list(DEFAULT_LAWS),
        help="map, wind-bias: adaptive laws",
    )
    p.add_argument(
        "--winds",
        type=_nonnegative_float,
        nargs="+",
        default=[0.0, 0.25, 0.5, 1.0, 1.5, 2.0],
        help="wind-bias: steady wind speeds [m/s]",
    )
    p.set_defaults(func=_cmd_conditions)


def _add_gain_options(group: argparse._ArgumentGroup, defaults) -> None:
    """--alpha, --Gamma, --k-w, --b-lower-factor, --b-upper-factor, with the defaults' values."""
    d = defaults
    group.add_argument("--alpha", type=_positive_float, default=d.alpha, help="VCP gain alpha [-]")
    group.add_argument(
        "--Gamma",
        type=_positive_float,
        default=d.Gamma,
        help="adaptation gain [kg^2] (the paper's 0.3 is in mg-m-s units: 0.3e-12 in SI)",
    )
    group.add_argument("--k-w", type=_nonnegative_float, default=d.k_w, help="yaw damping k_w [N m s]")
    group.add_argument(
        "--b-lower-factor",
        type=_positive_float,
        default=d.b_lower_factor,
        help="lower end of I_b as a multiple of the plant's b_w",
    )
    group.add_argument(
        "--b-upper-factor",
        type=_positive_float,
        default=d.b_upper_factor,
        help="upper end of I_b as a multiple of the plant's b_w",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``vcpflight`` command (SI units throughout)."""
    parser = argparse.ArgumentParser(
        prog="vcpflight",
        description="Virtual-control-point flight control for flapping-wing robots (SI units throughout).",
    )
    parser.add_argument("--version", action="version", version=f"vcpflight {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    from .experiments.lissajous import LissajousConfig

    d = LissajousConfig()
    lj = sub.add_parser(
        "lissajous",
        help="the paper's Lissajous tracking experiment (Fig. 2), with figures and a summary",
        description="VCP tracking of the Lissajous curve (35)-(37) by the adaptive controller (33) with (31), as in "
        "the paper's section 7.2, once per k_c. Writes Fig. 2(a)-(c), tracking error, tilt, inputs and V plots "
        "(PNG, PDF), summary.json/.csv, config.json and trajectory_kc<k>.npz to --out. SI units throughout.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    lj.add_argument("--out", type=Path, default=Path("results/lissajous"), help="output folder")
    lj.add_argument(
        "--scenario",
        choices=["paper", "authors-logged"],
        default="paper",
        help="paper: section 7.2 as printed, with the options below; authors-logged: the authors' logged "
        "run for --alpha with its own parameters (see 'vcpflight alpha-sweep'; only --alpha, --out and "
        "--no-plots apply)",
    )
    lj.add_argument("--no-plots", action="store_true", help="write the tables and trajectories only")
    lj.add_argument(
        "--k-c",
        dest="k_c_values",
        type=_nonnegative_float,
        nargs="+",
        default=list(d.k_c_values),
        help="eigenvalue shifts k_c [1/s], one run each",
    )
    lj.add_argument(
        "--controller",
        choices=["adaptive", "pfl"],
        default=d.controller,
        help="adaptive: (33) with (31); pfl: (33) with b_w known",
    )
    lj.add_argument(
        "--plant", choices=["robobee", "fuller2014"], default=d.plant, help="vehicle parameter set"
    )
    g = lj.add_argument_group("reference (35)-(37)")
    g.add_argument("--r-d", type=_nonnegative_float, default=d.r_d, help="amplitude r_d [m]")
    g.add_argument("--a", type=float, default=d.a, help="x frequency multiple a [-]")
    g.add_argument("--b", type=float, default=d.b, help="y frequency multiple b [-]")
    g.add_argument("--period", type=_positive_float, default=d.period, help="T_period [s]")
    g.add_argument(
        "--delta", type=float, default=d.delta, help="x phase delta [rad] (not given in the paper)"
    )
    g.add_argument("--z", type=float, default=d.z, help="height [m]")
    g = lj.add_argument_group("gains")
    _add_gain_options(g, d)
    g.add_argument(
        "--b-hat0",
        type=_positive_float,
        default=None,
        help="initial estimate b_hat(0) [N s/m] (default: the lower end of I_b)",
    )
    g = lj.add_argument_group("initial state")
    g.add_argument("--r0", type=float, nargs=3, default=list(d.r0), metavar=("X", "Y", "Z"), help="r(0) [m]")
    g.add_argument("--tilt0-deg", type=float, default=d.tilt0_deg, help="R(0): rotation angle [deg] ...")
    g.add_argument(
        "--tilt0-axis",
        type=float,
        nargs=3,
        default=list(d.tilt0_axis),
        metavar=("X", "Y", "Z"),
        help="... about this axis",
    )
    g = lj.add_argument_group("integration")
    g.add_argument("--t-final", type=_positive_float, default=d.t_final, help="duration [s]")
    g.add_argument("--output-dt", type=_positive_float, default=d.output_dt, help="output spacing [s]")
    g.add_argument("--rtol", type=_positive_float, default=d.rtol, help="CVODE relative tolerance")
    g.add_argument(
        "--atol", type=_positive_float, default=d.atol, help="CVODE absolute tolerance (SI state units)"
    )
    g.add_argument("--method", choices=["adams", "bdf", "erk"], default=d.method, help="integrator")
    g.add_argument(
        "--mode",
        choices=["continuous", "sampled"],
        default=d.mode,
        help="control law in the right-hand side, or sampled with a zero-order hold",
    )
    g.add_argument(
        "--sample-rate", type=_positive_float, default=d.sample_rate, help="controller rate [Hz] (sampled)"
    )
    g = lj.add_argument_group("actuator limits (none in the paper)")
    g.add_argument("--thrust-min", type=float, default=d.thrust_min, help="lower bound on T [m/s^2]")
    g.add_argument("--thrust-max", type=float, default=d.thrust_max, help="upper bound on T [m/s^2]")
    g.add_argument(
        "--torque-max", type=_positive_float, default=d.torque_max, help="bound on |tau_1|, |tau_2| [N m]"
    )
    g.add_argument(
        "--yaw-torque-max", type=_positive_float, default=d.yaw_torque_max, help="bound on |tau_3| [N m]"
    )
    g.add_argument(
        "--glyph-time",
        type=_nonnegative_float,
        default=d.glyph_time,
        help="Fig. 2(a) draws body glyphs for t below this [s]",
    )
    lj.set_defaults(func=_cmd_lissajous)

    design = sub.add_parser(
        "design",
        help="LQR gain, closed-loop eigenvalues and the Lemma 2 bound for the paper's RoboBee",
        description="Gain design of sections 5.1 and 7.1 (Q_c = diag(100,100,100,10,10,10), R_c = 0.01 I, "
        "I_b = [0.4, 4] x 2e-4 N s/m).",
    )
    design.add_argument("--alpha", type=_positive_float, default=3.0, help="VCP gain alpha [-] (default 3)")
    design.add_argument(
        "--k-c",
        type=_nonnegative_float,
        nargs="+",
        default=[0.0, 3.0],
        help="eigenvalue shifts k_c [1/s] (default 0 3)",
    )
    design.add_argument("--out", type=Path, default=None, help="folder for design.json (default: print only)")
    design.set_defaults(func=_cmd_design)
    feas = sub.add_parser(
        "feasibility",
        help="can the paper's Lissajous be flown within actuator limits? check, shaping, clipped runs",
        description="The exact tracking inverse of the paper's Lissajous curve against actuator limits (default: "
        "the authors' T in [0, 40] m/s^2, |tau_1|, |tau_2| <= 2e-6 N m), the shortest feasible period and largest "
        "feasible amplitude by bisection, and the adaptive controller (33) with the limits applied by clipping on "
        "the paper's reference and on the shaped one (docs/conditions.md). SI units.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    feas.add_argument("--k-c", type=_nonnegative_float, default=3.0, help="eigenvalue shift k_c [1/s]")
    feas.add_argument("--thrust-min", type=float, default=0.0, help="lower bound on T [m/s^2]")
    feas.add_argument("--thrust-max", type=float, default=40.0, help="upper bound on T [m/s^2]")
    feas.add_argument(
        "--torque-max", type=_positive_float, default=2e-6, help="bound on |tau_1|, |tau_2| [N m]"
    )
    feas.add_argument("--t-final", type=_positive_float, default=10.0, help="horizon of checks and runs [s]")
    feas.add_argument(
        "--check-dt", type=_positive_float, default=2e-4, help="step of the feasibility check [s]"
    )
    feas.add_argument(
        "--period-max", type=_positive_float, default=20.0, help="upper end of the period search [s]"
    )
    feas.add_argument(
        "--rel-tol", type=_positive_float, default=1e-2, help="relative width of the bisections"
    )
    feas.add_argument(
        "--blend-time", type=_positive_float, default=1.0, help="minimum-jerk start duration [s]"
    )
    feas.add_argument(
        "--out",
        type=Path,
        default=None,
        help="folder for feasibility.json and the figures (default: print only)",
    )
    feas.add_argument("--no-plots", action="store_true", help="with --out: write feasibility.json only")
    feas.set_defaults(func=_cmd_feasibility)
    _add_basin_parser(sub)
    _add_alpha_sweep_parser(sub)
    _add_view_parser(sub)
    _add_compare_parser(sub)
    _add_flapping_parser(sub)
    _add_conditions_parser(sub)
    return parser


class _Terminated(BaseException):
    """SIGTERM outside a chunked study: unwinds like KeyboardInterrupt does for SIGINT."""


def _raise_terminated(signum, frame) -> None:
    raise _Terminated


def _describe(exc: BaseException) -> str:
    """One line for an expected error: its message (an OSError's with the file name it concerns)."""
    if isinstance(exc, OSError) and exc.strerror:  # "[Errno 2] ..." without the errno
        text = exc.strerror
        if exc.filename is not None and str(exc.filename) not in text:
            text = f"{text}: {exc.filename}"
        return text
    text = str(exc) or type(exc).__name__
    return " ".join(text.split())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: sys.argv[1:]); returns the exit status.

    Before a subcommand runs, its ``--out`` folder (any subcommand with a ``--out`` path) is created
    and checked writable. An expected error (a bad value, a bad path, an invalid parameter, a file
    that cannot be written) is one line on stderr, ``vcpflight <command>: error: ...``, with exit
    status 2 for a bad value and 1 for a failed file operation or missing package; ``--debug`` shows
    the traceback instead. Ctrl-C and SIGTERM end with one line and status 130 / 143; a chunked
    study (``basin``, ``compare``, ``flapping``, ``conditions``) saves its finished chunks first and says how to resume.
    """
    import shlex
    import signal
    import threading

    from .experiments.checkpoint import StudyInterrupted, check_output_dir

    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)  # argparse reports its own errors: usage and one line, status 2
    command = f"vcpflight {args.command}"

    def fail(message: str, status: int) -> int:
        print(f"{command}: error: {message}", file=sys.stderr)
        return status

    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if in_main else None
    try:
        # `--out` is a folder, created and probed before any work; a subcommand whose outputs are
        # files names those options in `out_files`, and their folders are probed instead
        out_files = getattr(args, "out_files", ())
        for name in dict.fromkeys(("out", *out_files)):
            path = getattr(args, name, None)
            if isinstance(path, Path):
                check_output_dir(path.parent if name in out_files else path)
        return args.func(args)
    except StudyInterrupted as exc:
        if args.debug:
            raise
        resume = ["vcpflight", *argv] + ([] if "--resume" in argv else ["--resume"])
        print(f"{command}: {exc}; resume with: {shlex.join(resume)}", file=sys.stderr)
        return exc.exit_status
    except (KeyboardInterrupt, _Terminated) as exc:
        if args.debug:
            raise
        name, status = ("SIGTERM", 143) if isinstance(exc, _Terminated) else ("SIGINT", 130)
        print(f"{command}: interrupted by {name}", file=sys.stderr)
        return status
    except ValueError as exc:  # bad parameters (InvalidArgument from C++ included)
        if args.debug:
            raise
        return fail(_describe(exc), 2)
    except (OSError, ImportError) as exc:  # a path that cannot be written, a missing optional package
        if args.debug:
            raise
        return fail(_describe(exc), 1)
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)
