"""`python -m iavoid` runs the command-line interface."""

from iavoid.cli import main

raise SystemExit(main())
