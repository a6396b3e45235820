"""slipstep from Python: the closed-form apex-to-apex map of the active SLIP (Piovan and Byl),
one jump at a time or vectorised over numpy arrays, and the contract's methods (segment, plan,
experiment, execute, walk; campaigns in :mod:`slipstep.campaign`, on threads or on Dask).

Documents are the contract's (docs/INTERFACE.md) as Python dicts; every reader and writer is
the C++ library's, so a result is the one the CLI and the service give. Errors are
:class:`slipstep.FieldError` (with ``field`` and ``rule``); an infeasible jump or plan is a
status, not an error. A method's work runs with the GIL released, and Ctrl-C stops it
(KeyboardInterrupt).

A request may be given as a dict or as the path of its JSON file; relative file names inside
it (``terrain_file``, ``model``, ...) resolve against the file's folder, or for a dict against
``base_dir`` (default: the working directory).
"""

import json as _json
import os as _os
import pathlib as _pathlib

import numpy as _np

from . import _slipstep
from .errors import FieldError

__all__ = ["FieldError", "STATUS", "jump", "jumps", "segment", "plan", "experiment", "execute", "view", "walk",
           "plan_arrays", "footholds", "campaign", "version"]

version = _slipstep.version
#: The jump status names, indexed by the codes :func:`jumps` returns ("ok" is 0).
STATUS = tuple(_slipstep.status_names())


def jump(request=None, **fields):
    """One jump: a request dict of the contract's section 7 (``slip``, ``apex``, ``alpha_td``,
    ``foothold_height``, ``alpha_to`` or ``l_to``), or its fields as keyword arguments
    (keywords win). Returns the result dict: the step with ``"status": "ok"``, or
    ``{"status", "reason", "slip"}`` when the jump is infeasible; both echo the ``slip`` used.
    """
    doc = dict(request or {})
    doc.update(fields)
    return _json.loads(_slipstep.jump_json(_json.dumps(doc, allow_nan=False)))


_OUTPUTS = ("next_apex_x", "next_apex_y", "next_apex_vx", "foothold_x", "takeoff_x", "takeoff_y",
            "takeoff_vx", "takeoff_vy", "alpha_to", "l_to", "t_stance", "t_flight",
            "actuator_min", "actuator_max")


def jumps(apex_y, apex_vx, alpha_td, *, apex_x=0.0, foothold_height=0.0, slip=None, l_to=None,
          alpha_to=None):
    """The closed-form map over arrays, with numpy broadcasting (the GIL is released while it
    runs). ``slip`` is a dict as in a request (None: the physical defaults); give ``l_to`` or
    ``alpha_to`` (arrays or scalars; a NaN element jumps symmetrically) for a variable take-off.

    Returns a dict of arrays of the broadcast shape: ``next_apex_x``, ``next_apex_y``,
    ``next_apex_vx``, ``foothold_x``, ``takeoff_x``, ``takeoff_y``, ``takeoff_vx``,
    ``takeoff_vy``, ``alpha_to``, ``l_to``, ``t_stance``, ``t_flight``, ``actuator_min``,
    ``actuator_max`` (NaN where infeasible) and ``status`` (int8 codes, names in
    :data:`STATUS`; 0 is ok).
    """
    if l_to is not None and alpha_to is not None:
        raise FieldError("alpha_to: give alpha_to or l_to, not both", "alpha_to", "give alpha_to or l_to, not both")
    choice = l_to if l_to is not None else alpha_to
    parts = [apex_x, apex_y, apex_vx, alpha_td, foothold_height] + ([choice] if choice is not None else [])
    arrays = _np.broadcast_arrays(*[_np.asarray(p, dtype=_np.float64) for p in parts])
    shape = arrays[0].shape
    flat = [_np.ascontiguousarray(a.ravel()) for a in arrays]
    chosen = flat[5] if choice is not None else None
    out = _slipstep.jumps(flat[0], flat[1], flat[2], flat[3], flat[4],
                          chosen if l_to is not None else None,
                          chosen if alpha_to is not None else None,
                          "" if slip is None else _json.dumps(slip, allow_nan=False))
    return {k: v.reshape(shape) for k, v in out.items()}


# ---- the contract's methods ---------------------------------------------------------------------

def _request(request, base_dir):
    """(dict, base folder) of a request given as a dict or as the path of its JSON file."""
    if isinstance(request, (str, _os.PathLike)):
        path = _pathlib.Path(request)
        try:
            text = path.read_text()
        except OSError as e:
            raise FieldError(f"(request): {path}: {e.strerror}", "(request)", f"{path}: {e.strerror}") from None
        try:
            doc = _json.loads(text)
        except ValueError as e:
            raise FieldError(f"(request): {path}: not JSON ({e})", "(request)", f"{path}: not JSON ({e})") from None
        return doc, str(path.parent) if base_dir is None else str(base_dir)
    if not isinstance(request, dict):
        raise FieldError("(request): must be a dict or the path of a JSON file", "(request)",
                         "must be a dict or the path of a JSON file")
    return request, "" if base_dir is None else str(base_dir)


def _text(doc):
    return _json.dumps(doc, allow_nan=False)


def segment(terrain, resolution=None):
    """The terrain's segmentation into allowed and forbidden footholds (a terrain dict); with
    ``resolution`` (m) also the candidate footholds at that spacing."""
    params = {"terrain": terrain}
    if resolution is not None:
        params["resolution"] = resolution
    return _json.loads(_slipstep.segment_json(_text(params)))


def plan(request, *, base_dir=None):
    """A plan (``slipstep.plan/1``) for a plan request (``slipstep plan``'s input). Its
    ``status`` says whether it reached the goal (``reached``, ``partial``, ``infeasible``)."""
    doc, base = _request(request, base_dir)
    return _json.loads(_slipstep.plan_json(_text(doc), base))


def experiment(request, regulate=None, *, base_dir=None):
    """A speed or height regulation experiment (``slipstep experiment speed|height``):
    ``regulate`` is ``"speed"`` or ``"height"`` (or the request's own ``regulate`` field)."""
    doc, base = _request(request, base_dir)
    if regulate is not None:
        doc = dict(doc, regulate=regulate)
    return _json.loads(_slipstep.experiment_json(_text(doc), base))


def execute(plan, *, base_dir=None, **params):
    """Executes a plan (a ``slipstep.plan/1`` dict or file) on its robot model: the execution
    report. Keywords are the service's execute params: ``model`` (path), ``terrain`` (dict;
    default the plan's), ``corrections`` (bool), ``gaits`` (path or False), ``engine``
    (``"mujoco"``, the default, or ``"internal"``), ``replan`` (``{"horizon": m or None}``),
    ``foot_clearance`` (m, the 3-link's flight; 0: the plain profiles)."""
    doc, base = _request(plan, base_dir)
    return _json.loads(_slipstep.execute_json(_text(dict(params, plan=doc)), base))


def view(plan, report=None, trajectory=None, *, out=None, model=None, terrain=None, rate=None, title=None,
         base_dir=None):
    """The browser viewer's page (``slipstep view``): one self-contained HTML text drawing
    ``plan`` (a ``slipstep.plan/1`` dict or file) and, with ``report`` (an execution report, dict
    or file), the robot animated from ``trajectory`` (a ``slipstep.trajectory/1`` dict or file;
    default the report's own, as ``execute(..., trajectory={"rate": hz})`` returns it). Written to
    ``out`` when given; returned either way. ``rate``: frames per second of a plan's SLIP."""
    plan_doc, base = _request(plan, base_dir)
    params = {"plan": plan_doc}
    if report is not None:
        params["report"] = _request(report, base_dir)[0]
    if trajectory is not None:
        params["trajectory"] = _request(trajectory, base_dir)[0]
    for key, value in (("model", model), ("terrain", terrain), ("rate", rate), ("title", title)):
        if value is not None:
            params[key] = str(value) if key == "model" else value
    html = _slipstep.view_html(_text(params), base)
    if out is not None:
        with open(out, "w") as f:
            f.write(html)
    return html


def walk(request, *, base_dir=None):
    """The 5-DOF biped walking over the bipedal SLIP template (``slipstep walk``'s request)."""
    doc, base = _request(request, base_dir)
    return _json.loads(_slipstep.walk_json(_text(doc), base))


def plan_arrays(plan):
    """A plan's steps as arrays (one row per step): ``apex`` (n, 3: x, y, vx), ``foothold``
    (n, 2: x, y), ``alpha_td``, ``alpha_to``, ``l_to``, ``t_stance`` (n,) and ``next_apex``
    (n, 3). Radians, metres, seconds."""
    steps = plan.get("steps", [])
    def rows(part, keys):
        return _np.array([[s[part][k] for k in keys] for s in steps], dtype=_np.float64).reshape(len(steps), len(keys))
    return {"apex": rows("apex", ("x", "y", "vx")),
            "foothold": rows("foothold", ("x", "y")),
            "alpha_td": _np.array([s["alpha_td"] for s in steps], dtype=_np.float64),
            "alpha_to": _np.array([s["alpha_to"] for s in steps], dtype=_np.float64),
            "l_to": _np.array([s["l_to"] for s in steps], dtype=_np.float64),
            "t_stance": _np.array([s["t_stance"] for s in steps], dtype=_np.float64),
            "next_apex": rows("next_apex", ("x", "y", "vx"))}


def footholds(plan):
    """A plan's footholds as an (n, 2) array of (x, y) in metres."""
    return plan_arrays(plan)["foothold"]


from . import campaign  # noqa: E402  (the submodule needs the names above)
