"""``python -m sdfast`` is the ``sdfast`` command."""

from .cli import main

raise SystemExit(main())
