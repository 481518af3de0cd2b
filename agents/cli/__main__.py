"""``python -m agents.cli ...``: the same as ``ship-env ...``."""

import sys

from agents.cli.main import main

sys.exit(main())
