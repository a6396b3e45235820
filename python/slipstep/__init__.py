"""slipstep from Python: the closed-form apex-to-apex map of the active SLIP (Piovan and Byl),
one jump at a time or vectorised over numpy arrays.

Documents are the contract's (docs/INTERFACE.md) as Python dicts; every reader and writer is
the C++ library's, so a result is the one `slipstep jump` prints. Errors are
:class:`slipstep.FieldError` (with ``field`` and ``rule``); an infeasible jump is a status,
not an error.
"""

import json as _json

import numpy as _np

from . import _slipstep
from .errors import FieldError

__all__ = ["FieldError", "STATUS", "jump", "jumps", "version"]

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
