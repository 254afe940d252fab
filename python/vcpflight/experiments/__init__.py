"""Experiments: the paper's Lissajous run (Fig. 2) and studies built on the simulator."""

from .basin import BasinConfig, BasinResult, load_basin, run_basin
from .lissajous import LissajousConfig, run_lissajous, summarize, write_lissajous_outputs

__all__ = ["LissajousConfig", "run_lissajous", "summarize", "write_lissajous_outputs"]
__all__ += ["BasinConfig", "BasinResult", "load_basin", "run_basin"]
