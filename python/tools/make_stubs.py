"""Writes the type stubs of the modelview extension (python/modelview/_modelview.pyi)
from its own signatures and docstrings (pybind11 puts the signature on the first line
of each docstring). Run it after changing a binding:

    PYTHONPATH=build/python /usr/bin/python3 python/tools/make_stubs.py python/modelview/_modelview.pyi

tests/test_stubs.py checks that the committed stubs are what this writes."""

import inspect
import re
import sys

import modelview._modelview as ext

HEADER = '"""Type stubs of modelview._modelview (written by python/tools/make_stubs.py; do not edit)."""\n\n' \
         "from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union, overload\n\n" \
         "import numpy\n\n"


def plain_ndarray(text):
    """numpy.ndarray[numpy.float64[3, 1]] -> numpy.ndarray (brackets matched)."""
    out, i, key = [], 0, "numpy.ndarray["
    while True:
        j = text.find(key, i)
        if j < 0:
            return "".join(out) + text[i:]
        out.append(text[i:j] + "numpy.ndarray")
        depth, k = 1, j + len(key)
        while depth:
            depth += {"[": 1, "]": -1}.get(text[k], 0)
            k += 1
        i = k


def clean(text):
    """A pybind11 signature as stub syntax: local names, plain ndarray, no object reprs."""
    text = text.replace("modelview._modelview.", "")
    text = plain_ndarray(text)
    text = re.sub(r"<[^<>]* object at 0x[0-9a-f]+>", "...", text)
    text = re.sub(r"= Rigid3\([^)]*\)", "= ...", text)
    text = re.sub(r"<(\w+)\.(\w+): \d+>", r"\1.\2", text)  # enum defaults
    text = re.sub(r"= (RigMode|SensorKind)\.\w+", "= ...", text)
    text = re.sub(r": (object|handle)\b", ": Any", text)
    text = re.sub(r"-> object", "-> Any", text)
    text = re.sub(r"= None\b", "= ...", text)
    text = re.sub(r"= '[^']*'", "= ...", text)
    text = re.sub(r"= \[[^\]]*\]", "= ...", text)
    text = re.sub(r"= -?\d+(\.\d+)?(e[-+]?\d+)?", "= ...", text)
    text = re.sub(r"= (True|False)", "= ...", text)
    text = re.sub(r"\bStd", "", text)
    return text


def split_doc(doc):
    """(signature lines, the rest) of a pybind11 docstring."""
    lines = (doc or "").strip("\n").split("\n")
    if lines and lines[0].startswith("Overloaded function."):
        sigs = [re.sub(r"^\d+\. ", "", l) for l in lines if re.match(r"^\d+\. ", l)]
        return sigs, ""
    if not lines or not re.match(r"^\w+\(", lines[0]):
        return [], "\n".join(lines)
    return [lines[0]], "\n".join(lines[1:]).strip()


def docstring(text, indent):
    if not text:
        return ""
    text = text.replace('"""', "'''").replace("\\", "\\\\")
    return f'{indent}"""{text}"""\n'


def function_stub(name, obj, indent, method=False, static=False):
    sigs, doc = split_doc(obj.__doc__)
    if not sigs and name.startswith("__"):
        return ""  # inherited from object (no constructor from Python)
    out = []
    for sig in sigs or [f"{name}(*args, **kwargs) -> Any"]:
        sig = clean(sig)
        sig = re.sub(r"^\w+\(", f"{name}(", sig)
        if method and not static:
            sig = re.sub(r"^(\w+)\(self: \w+", r"\1(self", sig)
            sig = re.sub(r"^(\w+)\(arg0: \w+", r"\1(self", sig)
        if len(sigs) > 1:
            out.append(f"{indent}@overload\n")
        if static:
            out.append(f"{indent}@staticmethod\n")
        out.append(f"{indent}def {sig}:\n")
        out.append(docstring(doc, indent + "    ") or f"{indent}    ...\n")
    return "".join(out)


def property_stub(name, prop, indent):
    lines = (prop.fget.__doc__ if prop.fget else "").strip("\n").split("\n")
    ret, doc = "Any", "\n".join(lines[1:]).strip()
    m = re.match(r"^\(.*\) -> (.*)$", clean(lines[0]))
    if m:
        ret = m.group(1)
    else:
        doc = "\n".join(lines).strip()
    out = f"{indent}@property\n{indent}def {name}(self) -> {ret}:\n"
    out += docstring(doc, indent + "    ") or f"{indent}    ...\n"
    if prop.fset is not None:
        out += f"{indent}@{name}.setter\n{indent}def {name}(self, value: {ret}) -> None: ...\n"
    return out


def class_stub(name, cls):
    base = "ValueError" if issubclass(cls, BaseException) else ""
    out = f"class {name}({base}):\n" if base else f"class {name}:\n"
    if cls.__doc__:
        out += docstring(cls.__doc__.strip(), "    ")
    if base:
        return out + "    file: str\n    key: str\n    problem: str\n\n"
    members = getattr(cls, "__members__", None)
    if members:
        for member in members:
            out += f"    {member}: {name}\n"
        out += "    def __init__(self, value: int) -> None: ...\n    @property\n    def value(self) -> int: ...\n"
        out += "    @property\n    def name(self) -> str: ...\n\n"
        return out
    for attr, value in cls.__dict__.items():
        if attr.startswith("__") and attr not in ("__init__", "__len__", "__call__", "__mul__", "__eq__"):
            continue
        if isinstance(value, staticmethod):
            out += function_stub(attr, value.__func__, "    ", method=True, static=True)
        elif isinstance(value, property):
            out += property_stub(attr, value, "    ")
        elif callable(value):
            out += function_stub(attr, value, "    ", method=True)
    return out + "\n"


def stubs():
    text = HEADER
    names = sorted(n for n in dir(ext) if not n.startswith("_"))
    for n in names:
        obj = getattr(ext, n)
        if inspect.isclass(obj):
            text += class_stub(n, obj)
    for n in names:
        obj = getattr(ext, n)
        if not inspect.isclass(obj) and callable(obj):
            text += function_stub(n, obj, "")
    return text


if __name__ == "__main__":
    content = stubs()
    if len(sys.argv) > 1:
        with open(sys.argv[1], "w", encoding="utf-8") as f:
            f.write(content)
    else:
        sys.stdout.write(content)
