"""``python -m vcpflight``: the command line (see vcpflight.cli)."""

from .cli import main

raise SystemExit(main())
