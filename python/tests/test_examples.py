"""The examples run as a user runs them and say what they should."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

import modelview

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"


def run(script, *args, cwd):
    env = dict(os.environ, PYTHONPATH=str(pathlib.Path(modelview.__file__).resolve().parents[1]))  # the package under test
    r = subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)], capture_output=True, text=True,
                       timeout=600, cwd=cwd, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


def test_simulate_and_match_ends_within_the_success_rule(tmp_path):
    out = run("simulate_and_match.py", cwd=tmp_path)
    start = re.search(r"start: position ([\d.]+) m, heading ([\d.]+) deg", out)
    end = re.search(r"result: position ([\d.]+) m, heading ([\d.]+) deg", out)
    assert start and end, out
    assert float(end.group(1)) < min(0.25, float(start.group(1)))
    assert float(end.group(2)) < 2.0
    assert "success rule: True" in out


def test_plot_accuracy_writes_its_figure(tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "accuracy.png"
    out = run("plot_accuracy.py", png, 1, cwd=tmp_path)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000
    assert re.search(r"success \d+% of 4 frames", out), out


def test_the_readme_shows_the_first_example_as_it_is():
    readme = (EXAMPLES.parent / "README.md").read_text(encoding="utf-8")
    block = re.search(r"## Python\n.*?```python\n(.*?)```", readme, re.S)
    assert block, "README.md has no Python example"
    script = (EXAMPLES / "simulate_and_match.py").read_text(encoding="utf-8")
    code = script.split('"""', 2)[2].lstrip("\n")  # after the module docstring
    assert block.group(1) == code
