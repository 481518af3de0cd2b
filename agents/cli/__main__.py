"""``python -m agents.cli ...``: the same as ``ship-env ...``."""

import sys

from agents.cli.main import main

status = main()
# CPython (3.8+) exits a ``python -m`` run by re-raising SIGINT if a KeyboardInterrupt
# ever escaped code run from a string (``exec("...")``, as SciPy does on import), even one
# main() caught and reported: it keeps a flag, which the next such run resets. Reset it,
# so an interrupted run exits 130, as the ``ship-env`` script does.
exec("pass")
sys.exit(status)
