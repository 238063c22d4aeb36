"""``python -m dhp`` runs the command line."""

import sys

try:
    from dhp.cli import main
except KeyboardInterrupt:  # Ctrl-C while the libraries load: no traceback either
    print("dhp: interrupted", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
