"""Experiments: the paper's Lissajous run (Fig. 2) and studies built on the simulator."""

from .lissajous import LissajousConfig, run_lissajous, summarize, write_lissajous_outputs

__all__ = ["LissajousConfig", "run_lissajous", "summarize", "write_lissajous_outputs"]
