"""Almost-global stability checked by Monte Carlo (Theorems 7 and 8).

Theorem 7 (the PFL controller (15), b_w known) and Theorem 8 (the adaptive controller
(30)-(31), b_w only known to lie in I_b) say that the upright set M_up (21) is almost globally
asymptotically stable: every run converges to M_up or to the inverted set M_inv (22), and the
runs that converge to M_inv start on its stable manifold, a set of Lebesgue measure zero
(the linearisation (29) at M_inv has two positive eigenvalues). So from attitudes drawn
uniformly on SO(3), almost every run should end upright, and the slowest runs should be those
that start near the inverted attitude and linger there.

:func:`run_basin` runs the study: ``config.samples`` regulation runs of the VCP to a set point
by the C++ batch runner (:class:`vcpflight.BatchRunner`), in chunks of sample indices. By
default each chunk runs on the local C++ thread pool (``config.threads``, GIL released); with
``client=`` (a ``distributed.Client``, or a scheduler address) each chunk is a Dask task run on
the cluster's workers (one thread per task). Sample i depends only on ``(config.seed, i)``, so
both give the same table, whatever the chunk size, thread count or worker count (but for the
timing columns ``wall_time_s`` and ``cpu_time_s``, which are measurements).

The result (:class:`BasinResult`) holds one row per run: a NumPy structured array
(:attr:`BasinResult.table`) and, when pandas is installed, a DataFrame
(:attr:`BasinResult.frame`); :meth:`BasinResult.save` writes ``basin.npz``, ``basin.csv``,
``basin.parquet`` (when pyarrow is installed), ``summary.json`` and ``config.json``.

Outcome criteria (at the final output time t_f; defaults, all configurable):
UPRIGHT if tilt < 1 deg, |xi| < 1e-3 and |(omega_1, omega_2)| < 0.1 rad/s; INVERTED if
tilt > 179 deg with the same |xi| and |omega_xy| bounds; FAILED if the simulator reported a
failure (its message is kept); NOT_SETTLED otherwise. The settle time is the first output time
after which the tilt stays below 1 deg (outputs every ``output_dt`` = 0.01 s). Distances are
Eq. (8) to M_up and M_inv (:func:`vcpflight.analysis.regulation_set_distance`). Units: SI, angles in
degrees where the column name ends in ``_deg`` (the unit of each column is in
:data:`TABLE_COLUMNS`).

One module per concern: :mod:`.config` (the parameters and their validation), :mod:`.execution`
(local and Dask runs with progress), :mod:`.columns` (the explicit column table that builds the
table), :mod:`.statistics`, :mod:`.persistence` (:class:`BasinResult`, files), :mod:`.trajectories`
(single runs with full output), :mod:`.escape` (the escape from M_inv) and :mod:`.plots` (the
figures). This package exports every public name the single module had.
"""

from __future__ import annotations

from .columns import COLUMNS, OUTCOMES, TABLE_COLUMNS, TIMING_COLUMNS, Column, _table
from .config import BASELINES, PLANTS, BasinConfig
from .escape import (
    NEAR_INVERTED_DELTAS,
    escape_fit,
    inverted_escape_rate,
    near_inverted,
    near_inverted_states,
)
from .execution import _cached_runner, _chunks, _run_chunk, _run_chunk_index, run_basin
from .persistence import BasinResult, load_basin
from .statistics import format_basin_summary, slowest, summarize_basin, wilson_interval
from .trajectories import replay, simulate

__all__ = [
    "COLUMNS",
    "NEAR_INVERTED_DELTAS",
    "OUTCOMES",
    "TABLE_COLUMNS",
    "TIMING_COLUMNS",
    "BasinConfig",
    "BasinResult",
    "Column",
    "escape_fit",
    "format_basin_summary",
    "inverted_escape_rate",
    "load_basin",
    "near_inverted",
    "near_inverted_states",
    "replay",
    "run_basin",
    "simulate",
    "slowest",
    "summarize_basin",
    "wilson_interval",
]
