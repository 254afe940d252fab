"""Single runs of a study with full output: :func:`simulate` from a state, :func:`replay` of a
sample of the table."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..._core import SetPoint, SimulationResult, Simulator, State
from .config import BasinConfig

__all__ = ["replay", "simulate"]


def simulate(
    config: BasinConfig,
    x0: State,
    b_hat0: float | None = None,
    output_dt: float | None = None,
    t_final: float | None = None,
    meta: dict[str, Any] | None = None,
) -> SimulationResult:
    """One run of the study's closed loop from x0 (b_hat0 None: the study's b_hat(0)), with full
    output every ``output_dt`` [s] (default the study's) up to ``t_final`` (default the study's)."""
    runner = config.runner()
    if b_hat0 is None:
        b_hat0 = runner.make_initial_condition(x0.R)[1]
    options = runner.options.replace(
        output_dt=output_dt or runner.options.output_dt, t_final=t_final or runner.options.t_final
    )
    baseline = config.baseline()
    if baseline is None:
        sim = Simulator(runner.plant, runner.controller, runner.kind, SetPoint(runner.set_point), options)
    else:
        sim = Simulator(runner.plant, baseline, SetPoint(runner.set_point), options)
    info = {
        "controller": config.controller,
        "alpha": runner.gains.alpha,
        "b_w_true": runner.plant.b_w,
        "I_b": list(runner.gains.I_b),
        **(meta or {}),
    }
    return sim.run(x0, b_hat0).with_meta(info)


def replay(
    config: BasinConfig, index: int, output_dt: float | None = None, t_final: float | None = None
) -> SimulationResult:
    """Sample ``index`` of the study simulated again with full output, as a SimulationResult.

    With the study's output spacing (``output_dt`` None) and duration this is the very run the
    table summarises, step for step. Another spacing gives an equally accurate but not
    bit-identical run: CVODE estimates its first step size from the first output time.
    """
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or index < 0:
        raise ValueError(f"index must be an integer >= 0, got {index!r}")
    x0, b_hat0, seed = config.runner().initial_condition(int(index))
    return simulate(config, x0, b_hat0, output_dt, t_final, meta={"index": int(index), "seed": int(seed)})
