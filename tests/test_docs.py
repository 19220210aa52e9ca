"""The documentation runs as written: the README and every page of the site (docs/), each
```python block on its own in a fresh interpreter in an empty directory, with the values its
``# -> `` comments show; every ``sdfast ...`` command of their ```sh blocks and inline code,
from a fresh directory; the README's CI command and the realism mission are the project's
own; the Rust page's example is the crate's documentation test; the API reference has an
entry for every public name; the notebook runs."""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
# The pages whose examples run: the README and the site's pages (the reference pages hold
# only the generator's directives).
PAGES = {"README.md": README} | {
    str(p.relative_to(ROOT)): p.read_text() for p in sorted((ROOT / "docs").rglob("*.md")) if "reference" not in p.parts
}

# Each python block is run with a checker in front: a line `EXPR  # -> EXPECTED` (and an
# optional `  # remark` after it) becomes a check that EXPR equals EXPECTED to the decimals
# EXPECTED is written with.
CHECKER = r'''
import math
import numpy as np

def _close(got, want):
    """Equal to the decimals each number of the README is written with (a float's shortest
    repr is how it was written: 828.9 to 0.05, 32.26 to 0.005; integers exactly)."""
    if isinstance(want, (tuple, list)):
        got = list(got) if isinstance(got, (tuple, list, np.ndarray)) else got
        return isinstance(got, list) and len(got) == len(want) and all(_close(g, w) for g, w in zip(got, want))
    if isinstance(want, (bool, str, type(None))):
        return got == want
    if isinstance(want, int):
        return not isinstance(got, float) and got == want
    text = repr(want)
    decimals = len(text.split(".")[1]) if "." in text and "e" not in text else 0
    return abs(float(got) - want) <= 0.5 * 10.0 ** -decimals * (1 + 1e-9)

def _check(where, got, text):
    want = eval(text, {"inf": math.inf, "nan": math.nan})
    if not _close(got, want):
        raise AssertionError(f"{where}: got {got!r}, the page says {text}")
'''


def python_blocks() -> list[tuple[str, int, str]]:
    out = []
    for page, text in PAGES.items():
        for m in re.finditer(r"```python\n(.*?)```", text, re.DOTALL):
            out.append((page, text[: m.start()].count("\n") + 2, m.group(1)))
    return out


def with_checks(page: str, first_line: int, code: str) -> str:
    lines = []
    for k, line in enumerate(code.splitlines()):
        if "  # -> " in line:
            expr, _, rest = line.partition("  # -> ")
            expected = rest.split("  #")[0].strip()
            lines.append(f"_check({f'{page} line {first_line + k}'!r}, ({expr.strip()}), {expected!r})")
        else:
            lines.append(line)
    return CHECKER + "\n".join(lines) + "\n"


def needs_jsbsim(text: str) -> None:
    """Examples of the 6-DOF flights run where the jsbsim extra is installed."""
    if re.search(r"sixdof|sdfast\.envelope|--flight-model", text):
        pytest.importorskip("jsbsim")


@pytest.mark.parametrize(("page", "line", "code"), [pytest.param(*b, id=f"{b[0]}:{b[1]}") for b in python_blocks()])
def test_python_block_runs_as_written(tmp_path, page, line, code):
    needs_jsbsim(code)
    assert "  # -> " in code, f"{page} line {line}: a python block shows no output to check"
    proc = subprocess.run(
        [sys.executable, "-c", with_checks(page, line, code)], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-3000:]


def sdfast_commands() -> list[str]:
    """Every `sdfast ...` command line of the ```sh blocks, and every inline one with arguments."""
    out = []
    for text in PAGES.values():
        for block in re.findall(r"```sh\n(.*?)```", text, re.DOTALL):
            for line in block.splitlines():
                command = line.split("#")[0].strip()
                for part in command.split("&&"):
                    if part.strip().startswith("sdfast"):
                        out.append(part.strip())
        for span in re.findall(r"`(sdfast [^`]+)`", text):
            if re.match(r"sdfast (demo|examples|run \S+|simulate \S+)", span):
                out.append(span)
    return list(dict.fromkeys(out))


# A mission flown on the 6-DOF model takes 15 s or more: CI runs it (the slow marker).
@pytest.mark.parametrize(
    "command", [pytest.param(c, marks=pytest.mark.slow) if "--flight-model jsbsim" in c else c for c in sdfast_commands()]
)
def test_sdfast_command_runs_as_written(tmp_path, command):
    needs_jsbsim(command)
    args = command.split()[1:]
    proc = subprocess.run(
        [sys.executable, "-m", "sdfast", *args], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, f"{command}: {proc.stderr[-2000:]}"


def test_the_pages_show_commands_and_blocks():
    assert len(python_blocks()) >= 20 and len(sdfast_commands()) >= 20
    readme_blocks = [b for b in python_blocks() if b[0] == "README.md"]
    assert len(readme_blocks) >= 1 and len(README.splitlines()) <= 150


def test_ci_runs_the_readme_test_command():
    # The README's test command is its shell line that installs the test extra.
    commands = [ln for block in re.findall(r"```sh\n(.*?)```", README, re.DOTALL) for ln in block.splitlines()
                if ln.startswith('pip install ".[test]"')]  # fmt: skip
    assert len(commands) == 1 and "python -m pytest" in commands[0] and "cargo test" in commands[0]
    assert commands[0] in (ROOT / ".ci" / "run").read_text()


def test_realism_example_is_the_shipped_mission():
    section = PAGES["docs/guides/realism.md"]
    block = re.findall(r"```toml\n(.*?)```", section, re.DOTALL)[0]
    shipped = (ROOT / "python" / "sdfast" / "data" / "realism.toml").read_text()
    assert tomllib.loads(block) == tomllib.loads(shipped)


def test_readme_links_resolve():
    for target in re.findall(r"\]\(([^)#]+)", README):
        assert (ROOT / target).exists(), f"README links to {target}, which does not exist"


def test_the_rust_page_shows_the_crates_documentation_test():
    page = re.findall(r"```rust\n(.*?)```", PAGES["docs/guides/rust.md"], re.DOTALL)
    crate = (ROOT / "rust" / "src" / "lib.rs").read_text()
    doc = re.findall(r"//! ```\n(.*?)//! ```", crate, re.DOTALL)
    assert len(page) == 1 and len(doc) == 1
    lines = [ln[4:] if ln.startswith("//! ") else ln[3:] for ln in doc[0].splitlines()]
    assert "\n".join(lines).strip() == page[0].strip()


def test_the_api_reference_has_an_entry_for_every_public_name():
    import sdfast

    entries: dict[str, str] = {}
    for page in sorted((ROOT / "docs" / "reference").glob("*.md")):
        for name in re.findall(r"^::: sdfast\.(\S+)$", page.read_text(), re.MULTILINE):
            assert name not in entries, f"{name} has entries in {entries[name]} and {page.name}"
            entries[name] = page.name
    missing = sorted(set(sdfast.__all__) - set(entries))
    assert not missing, f"public names without a reference entry: {missing}"
    for name in entries:
        if name not in ("dask", "checkpoint", "sixdof", "envelope"):
            assert name in sdfast.__all__, f"docs/reference/{entries[name]}: {name} is not public"


def test_the_notebook_runs_and_shows_reports_as_tables(tmp_path, monkeypatch):
    import warnings

    monkeypatch.setenv("JUPYTER_PLATFORM_DIRS", "1")  # jupyter_core's paths, without its warning
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # the kernel machinery's own
        import nbformat
        from nbclient import NotebookClient

        nb = nbformat.read(ROOT / "docs" / "notebook.ipynb", as_version=4)
        NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    shown = {}
    for cell in nb.cells:
        if cell.cell_type == "code":
            data = [o.get("data", {}) for o in cell.outputs if o.output_type == "execute_result"]
            shown[cell.source.splitlines()[-1]] = data[0] if data else {}
    assert "<table" in shown["result"]["text/html"] and "formation" in shown["result"]["text/html"]
    assert "<table" in shown["result.formation"]["text/html"]
    assert "text/html" not in shown['rows["tp"][:3]']  # arrays stay as they are
    assert (tmp_path / "example4.png").exists() and (tmp_path / "flight.png").exists()


def _public():
    import sdfast

    return [(name, getattr(sdfast, name)) for name in sdfast.__all__ if name != "__version__"]


def _sections(doc: str) -> set[str]:
    return set(re.findall(r"^(\w[\w ]*)\n-{3,}$", doc, re.MULTILINE))


@pytest.mark.parametrize(("name", "obj"), _public(), ids=[n for n, _ in _public()])
def test_every_public_name_documents_its_sections(name, obj):
    """numpydoc everywhere: a function has Parameters (if it takes any), Returns, Raises and
    Examples; a class Attributes or Parameters, and Examples; a module Examples."""
    import inspect

    doc = inspect.getdoc(obj) or ""
    found = _sections(doc)
    if inspect.isclass(obj):
        wanted = {"Examples"} | ({"Attributes"} if "Parameters" not in found else set())
    elif inspect.ismodule(obj):
        wanted = {"Examples"}
    else:
        takes = bool(inspect.signature(obj).parameters)
        wanted = {"Returns", "Raises", "Examples"} | ({"Parameters"} if takes else set())
    assert not wanted - found, f"sdfast.{name}: its docstring has no {sorted(wanted - found)} section"
    assert ">>> " in doc, f"sdfast.{name}: its Examples show no >>> line"


@pytest.mark.parametrize(("name", "obj"), _public(), ids=[n for n, _ in _public()])
def test_docstring_examples_run_as_shown(name, obj):
    import doctest

    import numpy as np

    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    finder, runner = doctest.DocTestFinder(exclude_empty=True), doctest.DocTestRunner(optionflags=flags)
    out: list[str] = []
    for test in finder.find(obj, f"sdfast.{name}", globs={"np": np}):
        runner.run(test, out=out.append)
    assert runner.failures == 0, "".join(out)
