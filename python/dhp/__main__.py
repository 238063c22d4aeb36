"""``python -m dhp`` runs the command line."""

import sys

from dhp.cli import main

sys.exit(main())
