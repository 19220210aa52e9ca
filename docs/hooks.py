"""MkDocs hook: the site's figures are drawn by the build, from code (docs/figures.py), into
docs/figures/ (not committed) before the pages are read."""

import runpy
from pathlib import Path

HERE = Path(__file__).resolve().parent


def on_pre_build(config, **kwargs):
    runpy.run_path(str(HERE / "figures.py"), run_name="__main__")
