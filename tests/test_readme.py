"""The README's first example runs as written, and its commands are the CI's."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_first_example_runs():
    text = (ROOT / "README.md").read_text()
    code = re.findall(r"```python\n(.*?)```", text, re.DOTALL)[0]
    scope: dict[str, object] = {}
    exec(compile(code, "README.md", "exec"), scope)  # noqa: S102
    assert scope["res"].vertex == 0 and scope["batch"].success.all()


def test_ci_runs_the_readme_test_command():
    text = (ROOT / "README.md").read_text()
    command = 'pip install ".[test]" && python -m pytest && cargo test'
    assert command in text and command in (ROOT / ".ci" / "run").read_text()


def test_realism_example_is_the_shipped_mission():
    import tomllib

    text = (ROOT / "README.md").read_text()
    section = text.split("## Mission realism", 1)[1]
    block = re.findall(r"```toml\n(.*?)```", section, re.DOTALL)[0]
    shipped = (ROOT / "python" / "sdfast" / "data" / "realism.toml").read_text()
    assert tomllib.loads(block) == tomllib.loads(shipped)
