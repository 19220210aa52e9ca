"""The missions shipped with sdfast, by name: ``sdfast.examples.path("example4")``, and
``sdfast run example4`` or ``sdfast examples --copy DIR`` on the command line.

Examples
--------
>>> import sdfast
>>> sdfast.examples.names()[:2], sdfast.examples.path("example4").name
(['example3', 'example4'], 'example4.toml')
"""

from __future__ import annotations

import shutil
from importlib import resources
from pathlib import Path

from .errors import SdfastError


def _data() -> Path:
    # The package is installed as files (a wheel), so its data folder is a real directory.
    return Path(str(resources.files("sdfast").joinpath("data")))


def names() -> list[str]:
    """The shipped missions' names, sorted (the file names without ``.toml``)."""
    return sorted(p.stem for p in _data().glob("*.toml"))


def path(name: str) -> Path:
    """The file of the shipped mission ``name`` (with or without ``.toml``)."""
    if not isinstance(name, str):
        raise TypeError(f"name: expected a mission name, got {type(name).__name__}")
    stem = name.removesuffix(".toml")
    found = _data() / f"{stem}.toml"
    if stem not in names():
        raise SdfastError(f"name: no shipped mission {name!r} (there are: {', '.join(names())})")
    return found


def describe(name: str) -> str:
    """The first sentence of the shipped mission ``name``'s opening comment."""
    lines = []
    for line in path(name).read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("# ").strip())
    text = " ".join(lines)
    return text.split(". ")[0].rstrip(".") + "." if text else ""


def copy(directory: str | Path) -> list[Path]:
    """Copy every shipped mission into ``directory`` (made if missing); returns the new files.
    Existing files are not overwritten: an error names the first one."""
    target = Path(directory)
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SdfastError(f"directory: cannot make {target} ({exc.strerror or exc})") from None
    out = []
    for name in names():
        dest = target / f"{name}.toml"
        if dest.exists():
            raise SdfastError(f"directory: {dest} exists already; copy into an empty directory")
        out.append(dest)
    for name, dest in zip(names(), out):
        shutil.copyfile(path(name), dest)
    return out


def resolve(mission: str) -> Path:
    """A mission file: ``mission`` itself when it exists, else the shipped mission of that
    name (so ``sdfast run example4`` works from any directory)."""
    given = Path(mission)
    if given.exists() or given.parent != Path("."):
        return given
    stem = given.name.removesuffix(".toml")
    return path(stem) if stem in names() else given
