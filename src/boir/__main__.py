"""``python -m boir`` runs the command line."""

import sys

from boir.cli import main

sys.exit(main())
