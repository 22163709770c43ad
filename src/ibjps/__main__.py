"""``python -m ibjps`` runs the command line (same as the ``ibjps`` script)."""

from ibjps.cli import main

raise SystemExit(main())
