"""ModelView from Python: scenes, sensors, simulation, feature prediction, matching,
recognition and every display, with numpy arrays in and out (docs/python.md).

Frames and units: ``x_in_b = b_from_a * x_in_a`` (metres). Sensor frames: +Z forward,
+X right, +Y down. The model (world) frame W: +x the vehicle's nose, +y up, +z its right.
Pixels ``(u, v)`` = (column, row). Angles are radians unless a name ends in ``_deg``.

Bad input raises :class:`InputError` (a :class:`ValueError`) whose message names the
file or argument and the problem, as the command line prints it.
"""

from ._modelview import *  # noqa: F401,F403  (the extension: python/src/*.cc)
from ._modelview import __doc__ as _extension_doc  # noqa: F401
from .batch import batch_results  # noqa: F401

__all__ = [name for name in dir() if not name.startswith("_")]
