"""The README's Python example runs as written (documentation that cannot rot)."""
from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_structure_example_runs():
    """Execute the README's ``python`` block; its static deflection is downward (sign check)."""
    code = re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1)
    ns: dict = {}
    exec(compile(code, str(README), "exec"), ns)
    assert ns["static"].u(ns["nodes"][50])[2] < 0.0
    assert len(ns["modes"].frequencies_hz) == 6


def test_readme_commands_match_ci():
    """The test command in the README is the one .ci/run calls."""
    ci = (README.parent / ".ci" / "run").read_text()
    assert ".venv/bin/python -m pytest -q -n 2 --dist loadfile tests" in README.read_text()
    assert ".venv/bin/python -m pytest -q -n 2 --dist loadfile tests" in ci
