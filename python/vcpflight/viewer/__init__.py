"""See a flight: an interactive 3D replay of any run, and video / GIF export.

:func:`write_replay` writes one self-contained HTML page (three.js inlined from Debian's
``libjs-three``) that opens from ``file://``; :func:`show` puts the same page inline in a
Jupyter notebook; :func:`write_video` renders an MP4 or GIF with matplotlib and ffmpeg. Runs
come from ``.npz`` files (:func:`load_run`), :class:`vcpflight.SimulationResult` objects or
:class:`ReplayRun` objects; long runs are thinned to a frame budget (:func:`decimate`).
"""

from .data import DEFAULT_ALPHA, DEFAULT_L, ReplayRun, decimate, load_run
from .page import BODY_GEOMETRY_MM, as_runs, find_three_js, replay_html, show, write_replay
from .video import write_video

__all__ = [
    "BODY_GEOMETRY_MM",
    "DEFAULT_ALPHA",
    "DEFAULT_L",
    "ReplayRun",
    "as_runs",
    "decimate",
    "find_three_js",
    "load_run",
    "replay_html",
    "show",
    "write_replay",
    "write_video",
]
