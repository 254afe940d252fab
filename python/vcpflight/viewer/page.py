"""The replay page: one self-contained HTML file (three.js inlined), for a browser or Jupyter.

Why three.js, inlined from Debian's ``libjs-three``: the page must open from ``file://`` or an
e-mail attachment with nothing fetched at view time, and inside Jupyter. meshcat and Rerun
need a server (or a native viewer) to stream the scene; plotly's offline HTML embeds plotly.js
(~3.5 MB) but its 3D scenes have no rigid-body transforms, so every frame's body would be
re-sent as vertices. three.js draws a rigid body per frame from one 4x4 matrix, so a frame is
just the run's state (t, r, R, ...), and its minified build is 0.85 MB. The page embeds the
installed ``three.min.js`` and ``OrbitControls.js`` (MIT licence) when it is written; nothing
of three.js is copied into this package.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, Union

import numpy as np

from .data import ReplayRun, decimate, load_run

__all__ = [
    "BODY_GEOMETRY_MM",
    "THREE_JS_DIRS",
    "find_three_js",
    "replay_html",
    "write_replay",
    "show",
    "as_runs",
]

#: Where Debian's libjs-three (Debian 12: r111) installs three.js; the first that holds it is used.
THREE_JS_DIRS = (Path("/usr/share/javascript/three"), Path("/usr/share/nodejs/three"))

#: The body as drawn [mm], in the body frame (CoM at the origin, z along the thrust). Drawing
#: dimensions of a RoboBee-like vehicle, not model parameters: the airframe ~13 mm tall with
#: its top at the wing hinges, each wing 15 mm long (Ma, Chirarattananon, Fuller, Wood,
#: Science 2013: ~3 cm wing span), a ~4 mm chord, the leading edge 2 mm above the centre of
#: pressure at l = 9 mm (Fuller et al. 2014; the paper's l), so the wing's mid-chord sits at l.
BODY_GEOMETRY_MM = {
    "body_height": 13.0,
    "body_top": 11.0,
    "body_width": 3.0,
    "body_depth": 5.0,
    "wing_span": 15.0,
    "wing_chord": 4.0,
    "leading_edge_z": 11.0,
    "hinge_offset": 1.5,
    "axis_length": 20.0,
}

#: Run colours (matplotlib's tab10), in order.
COLORS = ("#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#7f7f7f")

RunLike = Union[str, Path, ReplayRun, Any]


def find_three_js() -> tuple[Path, Path]:
    """The paths of ``three.min.js`` and the classic ``OrbitControls.js`` of Debian's libjs-three.

    Raises
    ------
    RuntimeError if libjs-three is not installed (``apt-get install libjs-three``;
    ``scripts/setup.sh`` installs it).
    """
    for d in THREE_JS_DIRS:
        three, orbit = d / "three.min.js", d / "examples" / "js" / "controls" / "OrbitControls.js"
        if three.is_file() and orbit.is_file():
            return three, orbit
    raise RuntimeError(
        "the replay page needs three.js from Debian's libjs-three package (three.min.js and "
        f"examples/js/controls/OrbitControls.js in one of {[str(d) for d in THREE_JS_DIRS]}); "
        "install it with: apt-get install libjs-three (scripts/setup.sh does)"
    )


def as_runs(runs: RunLike | Sequence[RunLike], labels: Sequence[str] | None = None) -> list[ReplayRun]:
    """Runs from paths (``.npz``), :class:`ReplayRun` s or :class:`vcpflight.SimulationResult` s."""
    if isinstance(runs, (str, Path, ReplayRun)) or hasattr(runs, "save_npz"):
        runs = [runs]
    runs = list(runs)
    if not runs:
        raise ValueError("runs must hold at least one run, got none")
    if labels is not None and len(labels) != len(runs):
        raise ValueError(f"labels must give one label per run ({len(runs)}), got {len(labels)}")
    out = []
    for i, run in enumerate(runs):
        label = None if labels is None else labels[i]
        if isinstance(run, ReplayRun):
            out.append(run if label is None else replace(run, label=label))
        elif isinstance(run, (str, Path)):
            out.append(load_run(run, label))
        elif hasattr(run, "save_npz"):
            out.append(ReplayRun.from_trajectory(run, label))
        else:
            raise ValueError(
                f"runs[{i}] must be a path, a ReplayRun or a SimulationResult, got {type(run).__name__}"
            )
    return out


def _b64(a: np.ndarray, dtype: str = "<f4") -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype=dtype).tobytes()).decode("ascii")


def _run_payload(run: ReplayRun, color: str) -> dict[str, Any]:
    arrays = {"r": run.r, "R": run.R, "vcp": run.vcp, "tilt": run.tilt}
    optional = {
        "phi": run.phi,
        "thrust": run.thrust,
        "b_hat": run.b_hat,
        "err": run.tracking_error,
        "wing_stroke": run.wing_stroke,
    }
    arrays.update({k: v for k, v in optional.items() if v is not None})
    return {
        "label": run.label,
        "color": color,
        "alpha": run.alpha,
        "l": run.l,
        "b_w": run.b_w,
        "n": len(run.t),
        "n_source": run.n_source,
        "arrays": {k: _b64(v) for k, v in arrays.items()},  # float32: 0.1 um at 1 m, 2e-7 rad
        "arrays64": {"t": _b64(run.t, "<f8")},  # time in float64, so a seek to t lands on the frame at t
    }


def replay_html(
    runs: RunLike | Sequence[RunLike],
    *,
    labels: Sequence[str] | None = None,
    title: str = "vcpflight replay",
    max_frames: int = 4000,
    max_rate: float = 200.0,
    speed: float = 0.25,
    layout: str = "overlay",
    body_scale: float = 1.0,
    thrust_scale: float = 5e-4,
    trail: float = 0.0,
) -> str:
    """The replay page of ``runs`` as one self-contained HTML string.

    Parameters
    ----------
    runs : one or several runs (``.npz`` paths, :class:`ReplayRun`, :class:`vcpflight.SimulationResult`).
    labels : legend texts, one per run (default: from each run's metadata).
    title : the page title.
    max_frames, max_rate : the frame budget per run, see :func:`vcpflight.viewer.decimate`.
    speed : initial playback speed (simulated seconds per wall-clock second).
    layout : "overlay" (all runs in one scene) or "side" (one pane per run, one camera).
    body_scale : initial magnification of the airframe and wings (1: to scale).
    thrust_scale : length of the thrust arrow per unit thrust [m per m/s^2] (default: ~5 mm per g).
    trail : the CoM and VCP traces show the last ``trail`` seconds [s]; 0: the whole past.

    The page's URL may set the start: ``#t=1.5&play=0&speed=0.1&layout=side&scale=4&follow=1&trail=0.5``.
    """
    if layout not in ("overlay", "side"):
        raise ValueError(f"layout must be 'overlay' or 'side', got {layout!r}")
    for name, value in (("speed", speed), ("body_scale", body_scale), ("thrust_scale", thrust_scale)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be finite and > 0, got {value}")
    if not (np.isfinite(trail) and trail >= 0):
        raise ValueError(f"trail must be finite and >= 0 [s], got {trail}")
    three, orbit = find_three_js()
    decimated = [decimate(r, max_frames, max_rate) for r in as_runs(runs, labels)]
    data = {
        "runs": [_run_payload(r, COLORS[i % len(COLORS)]) for i, r in enumerate(decimated)],
        "geometry": BODY_GEOMETRY_MM,
        "speed": speed,
        "layout": layout,
        "body_scale": body_scale,
        "thrust_scale": thrust_scale,
        "trail": trail,
    }
    note = (
        "Drag to orbit, wheel to zoom, right-drag to pan; click a plot to seek; space plays/pauses. "
        "Body to scale (airframe 13 mm, wings 15 mm; the body option magnifies it). Red: the reference "
        "and its current point; coloured line: the VCP r + (1 + alpha) l R e3; dashed: the CoM; grey rod: "
        "CoM to VCP; orange arrow: thrust T along body z from the wings' centre of pressure (violet when T < 0), "
        f"{thrust_scale * 9.81 * 1e3:.2g} mm per g. Body axes: x red, y green, z blue."
    )
    page = (Path(__file__).with_name("replay.html")).read_text()
    parts = {
        "@@TITLE@@": html.escape(title),
        "@@NOTE@@": html.escape(note),
        "@@DATA@@": json.dumps(data).replace("</", "<\\/"),
        "@@THREE@@": _script_text(three),
        "@@ORBIT@@": _script_text(orbit),
        "@@REPLAY@@": _script_text(Path(__file__).with_name("replay.js")),
    }
    for key, value in parts.items():
        page = page.replace(key, value, 1)
    return page


def _script_text(path: Path) -> str:
    text = path.read_text(encoding="utf-8")
    if "</script" in text.lower():
        raise RuntimeError(f"{path} contains '</script' and cannot be inlined")
    return text


def write_replay(
    runs: RunLike | Sequence[RunLike], path: str | Path, *, open_browser: bool = False, **kwargs: Any
) -> Path:
    """Write :func:`replay_html` of ``runs`` to ``path`` (and open it in the default browser)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(replay_html(runs, **kwargs), encoding="utf-8")
    if open_browser:
        import webbrowser

        webbrowser.open(path.resolve().as_uri())
    return path


def show(runs: RunLike | Sequence[RunLike], *, height: int = 620, **kwargs: Any) -> Any:
    """The replay inline in a Jupyter notebook (an ``<iframe srcdoc>``: no server, no files).

    Returns an :class:`IPython.display.HTML` object; keyword arguments go to :func:`replay_html`.
    """
    from IPython.display import HTML

    if not (isinstance(height, int) and height > 0):
        raise ValueError(f"height must be an integer > 0 [px], got {height}")
    doc = html.escape(replay_html(runs, **kwargs), quote=True)
    return HTML(
        f'<div><iframe srcdoc="{doc}" style="width: 100%; height: {height}px; border: 1px solid #ddd;"></iframe></div>'
    )
