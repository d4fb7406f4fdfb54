"""``python -m emdamper``: the command line."""

from emdamper.cli import main

raise SystemExit(main())
