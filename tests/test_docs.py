"""The documentation runs: docstring examples and the README's Python example (issue 14)."""

import doctest
import re
from pathlib import Path

import pytest

import importlib

import granwave.api

README = Path(__file__).resolve().parents[1] / "README.md"


ENGINE_FREE = ("granwave.results", "granwave.results.speed", "granwave.scenes.lattice_wave", "granwave.scenes.lattice_hooke",
               "granwave.scenes.lattice_probe")
"""Modules whose docstring examples run without LAMMPS."""


@pytest.mark.parametrize("name", [*ENGINE_FREE, pytest.param("granwave.api", marks=pytest.mark.lammps)])
def test_docstring_examples(name):
    module = importlib.import_module(name)
    failures, tried = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert tried > 0 and failures == 0


@pytest.mark.lammps
def test_readme_python_examples(tmp_path, monkeypatch, capsys):
    """Every ```python block of the README runs as written (in a scratch directory); the API
    example prints the measured v_P with its error against the theory."""
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)
    for code in blocks:
        exec(compile(code, str(README), "exec"), {})
    out = capsys.readouterr().out
    assert re.search(r"v_P = 218\.4\d m/s, [-+]\d\.\de-0\d from the theory's 218\.51 m/s", out), out
