"""Shared fixtures: the modelview package under test (PYTHONPATH=build/python, which
ctest sets), the command-line executable beside it, and the shared data folder
(tests needing it skip when it is absent)."""

import pathlib

import numpy as np
import pytest

import modelview as mv

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]
SHARED_DIR = SOURCE_DIR.parent / "shared"


@pytest.fixture(scope="session")
def modelview_exe():
    """build/apps/modelview: the package lives in build/python/modelview."""
    exe = pathlib.Path(mv.__file__).resolve().parents[2] / "apps" / "modelview"
    if not exe.exists():
        pytest.skip(f"no command-line executable at {exe}")
    return str(exe)


@pytest.fixture(scope="session")
def shared_dir():
    if not SHARED_DIR.is_dir():
        pytest.skip(f"no shared data folder at {SHARED_DIR}")
    return SHARED_DIR


@pytest.fixture(scope="session")
def frame():
    """One simulated frame (held-out seed 11, APC at 90 m, heading 40 degrees)."""
    return mv.simulate(mv.SimOptions(seed=11, range_m=90.0, heading_rad=np.radians(40.0)))


def project_pinhole(k, points_in_sensor):
    """Eq 1 by hand (no distortion): u = su X/Z + tu, v = sv Y/Z + tv."""
    p = np.asarray(points_in_sensor, dtype=float)
    return np.stack([k.su * p[:, 0] / p[:, 2] + k.tu, k.sv * p[:, 1] / p[:, 2] + k.tv], axis=1)
