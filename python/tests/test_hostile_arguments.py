"""No call can crash the interpreter: every public function, constructor and method is
called with wrong types, wrong shapes, NaNs, infinities and huge values, and each call
either works or raises a Python exception (pytest's faulthandler names the call that
would have crashed)."""

import itertools

import numpy as np
import pytest

import modelview as mv

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")  # numpy: bool() of an empty array

BAD = [None, np.nan, np.inf, -1, 0, 10**12, "", "no-such-file.yaml", [], [np.nan] * 3, np.zeros((0, 3)),
       np.zeros((2, 2)), np.full((3, 3), np.nan), np.zeros((5, 5, 7), np.float32), np.zeros(12), {"a": 1}, object()]

# Calls that would do real work when given an acceptable value: not swept with every value.
SLOW = {"simulate", "simulate_dataset", "match", "recognize", "MatchErrorFunction", "Views", "Renderer"}


def calls_of(fn, arity):
    for args in itertools.product(BAD, repeat=arity):
        yield args


def survive(fn, args):
    try:
        fn(*args)
    except (TypeError, ValueError, IndexError, KeyError, RuntimeError, OverflowError, MemoryError):
        pass


def test_module_functions_survive_bad_arguments(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # any file a call writes lands here
    for name in sorted(n for n in dir(mv) if not n.startswith("_")):
        fn = getattr(mv, name)
        if not callable(fn) or isinstance(fn, type) and issubclass(fn, BaseException):
            continue
        for arity in (0, 1, 2) if name not in SLOW else (1,):
            for args in calls_of(fn, arity):
                if name in SLOW and args and isinstance(args[0], (int, float)) and not isinstance(args[0], bool):
                    continue
                survive(fn, args)


def instances(frame):
    scene = frame.scene("f/scene.yaml")
    model = mv.builtin_model("apc")
    return [mv.Rigid3(), frame.rig.sensor("color").model, mv.SpinningLidar([2.0, -10.0], 360), mv.UnorderedPoints(),
            frame.rig, scene, frame.data(), model, mv.Predictor(model), frame, mv.SimOptions(), mv.match_options(),
            mv.CancelToken()]


def test_methods_survive_bad_arguments(frame, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for obj in instances(frame):
        for name in sorted(n for n in dir(type(obj)) if not n.startswith("_") or n in ("__call__", "__mul__")):
            attr = getattr(type(obj), name)
            if isinstance(attr, property):
                for v in BAD if attr.fset else []:
                    try:
                        setattr(obj, name, v)
                    except (TypeError, ValueError, IndexError):
                        pass
                continue
            method = getattr(obj, name)
            if not callable(method) or name in ("save", "write", "cancel"):
                continue
            for arity in (0, 1, 2, 3):
                for args in calls_of(method, arity) if arity < 3 else [tuple(BAD[i] for i in (9, 10, 12))]:
                    survive(method, args)


def test_writing_methods_refuse_bad_paths_without_crashing(frame, tmp_path):
    scene = frame.scene(str(tmp_path / "s.yaml"))
    for path in ["", str(tmp_path / "missing-dir" / "x.yaml"), "/proc/x.yaml", str(tmp_path)]:
        with pytest.raises(ValueError):
            scene.save(path)
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "mine.txt").write_text("keep")
    with pytest.raises(ValueError):
        frame.write(str(tmp_path / "taken"))
    assert (tmp_path / "taken" / "mine.txt").read_text() == "keep"
