"""The README's Python section runs: every ```python block under "## Using it from Python" is
executed, in order and in one namespace, in a scratch directory (so the README cannot rot)."""
import re

import pytest

from conftest import SOURCE_DIR

HEADING = "## Using it from Python"


def python_blocks():
    text = (SOURCE_DIR / "README.md").read_text()
    lines = text.splitlines()
    try:
        start = lines.index(HEADING)
    except ValueError:
        pytest.fail("README.md has no %r section" % HEADING)
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    section = "\n".join(lines[start:end])
    return re.findall(r"^```python\n(.*?)^```", section, flags=re.S | re.M)


def test_the_readme_python_section_runs(tmp_path, monkeypatch, capsys, render_lib):
    blocks = python_blocks()
    assert blocks, "the Python section has no ```python block"
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__readme__"}
    for i, code in enumerate(blocks):
        exec(compile(code, "README.md (python block %d)" % (i + 1), "exec"), namespace)
    # The snippet's promises, checked on what it left behind.
    assert (tmp_path / "snapshot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "policy.safetensors").exists() and (tmp_path / "checkpoint.safetensors").exists()
