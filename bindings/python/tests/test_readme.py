"""The README's Python example, run as it is written, so that it cannot rot."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import REPO


def readme_python_example() -> str:
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    section = readme.split("\n## Python\n", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, re.DOTALL)
    assert match, "README.md's Python section has no ```python block"
    return match.group(1)


def test_the_readme_python_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # Run where the example expects to be: a folder with scenes/ in it.
    (tmp_path / "scenes").symlink_to(REPO / "scenes", target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    exec(compile(readme_python_example(), "README.md", "exec"), {"__name__": "__readme__"})
    png = tmp_path / "cornell.png"
    assert png.read_bytes().startswith(b"\x89PNG")
