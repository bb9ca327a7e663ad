"""``python -m stereorig``: the command line."""

from __future__ import annotations

from stereorig.cli.main import main

raise SystemExit(main())
