"""``python -m fastcable``: the ``fastcable`` command."""

from fastcable.cli import main

raise SystemExit(main())
