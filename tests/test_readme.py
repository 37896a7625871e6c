"""The README's Python examples run as written."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def python_blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_has_its_examples():
    assert len(python_blocks()) >= 2


@pytest.mark.slow
@pytest.mark.parametrize("index", range(len(python_blocks())))
def test_a_readme_example_runs(index, capsys):
    block = python_blocks()[index]
    exec(compile(block, f"README.md python block {index}", "exec"), {})
    if "print(" in block:  # it prints what it computed
        assert capsys.readouterr().out.strip()
