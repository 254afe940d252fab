"""The ``vcpflight`` command line.

Subcommands:

``design``
    The gain design of sections 5.1 and 7.1 for the paper's RoboBee: LQR gain, closed-loop
    eigenvalues, the Lemma 2 / Theorem 8 bound and k_p, for each k_c given.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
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


def _cmd_design(args: argparse.Namespace) -> int:
    from .design import design_report, format_design_report

    reports = []
    for k_c in args.k_c:
        gains = Gains(alpha=args.alpha, k_c=k_c)
        report = design_report(gains=gains)
        reports.append(report)
        print(format_design_report(report))
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        path = args.out / "design.json"
        path.write_text(json.dumps(reports, indent=2))
        print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``vcpflight`` command (SI units throughout)."""
    parser = argparse.ArgumentParser(
        prog="vcpflight",
        description="Virtual-control-point flight control for flapping-wing robots (SI units throughout).",
    )
    parser.add_argument("--version", action="version", version=f"vcpflight {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    design = sub.add_parser(
        "design",
        help="LQR gain, closed-loop eigenvalues and the Lemma 2 bound for the paper's RoboBee",
        description="Gain design of sections 5.1 and 7.1 (Q_c = diag(100,100,100,10,10,10), R_c = 0.01 I, "
        "I_b = [0.4, 4] x 2e-4 N s/m).",
    )
    design.add_argument("--alpha", type=_positive_float, default=3.0, help="VCP gain alpha [-] (default 3)")
    design.add_argument(
        "--k-c", type=_nonnegative_float, nargs="+", default=[0.0, 3.0], help="eigenvalue shifts k_c [1/s] (default 0 3)"
    )
    design.add_argument("--out", type=Path, default=None, help="folder for design.json (default: print only)")
    design.set_defaults(func=_cmd_design)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: sys.argv[1:]); returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:  # bad parameters reach the user as one clear line
        print(f"vcpflight {args.command}: error: {exc}", file=sys.stderr)
        return 2
