"""The documentation runs: docstring examples and the README's Python example (issue 14)."""

import doctest
import re
from pathlib import Path

import pytest

import granwave.api
import granwave.results

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.parametrize("module", [granwave.results, pytest.param(granwave.api, marks=pytest.mark.lammps)],
                         ids=lambda m: m.__name__)
def test_docstring_examples(module):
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
