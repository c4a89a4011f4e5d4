"""The committed type stubs are what python/tools/make_stubs.py writes from the module
(so they cannot fall behind a binding), parse, and name everything the module offers."""

import ast
import importlib.util
import pathlib

import modelview._modelview as ext

ROOT = pathlib.Path(__file__).resolve().parents[1]


def load_generator():
    spec = importlib.util.spec_from_file_location("make_stubs", ROOT / "tools" / "make_stubs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_committed_stubs_are_current_and_complete():
    committed = (ROOT / "modelview" / "_modelview.pyi").read_text(encoding="utf-8")
    assert load_generator().stubs() == committed, "run python/tools/make_stubs.py (docs/python.md)"
    tree = ast.parse(committed)
    defined = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = {n for n in dir(ext) if not n.startswith("_")}
    assert public <= defined, public - defined


def test_every_public_function_and_class_has_a_docstring():
    for name in (n for n in dir(ext) if not n.startswith("_")):
        obj = getattr(ext, name)
        doc = (obj.__doc__ or "").strip()
        lines = [l for l in doc.split("\n")[1:] if l.strip()] if callable(obj) and not isinstance(obj, type) else [doc]
        assert lines and lines[0], name
