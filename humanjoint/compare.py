"""``python -m humanjoint.compare LEFT/results RIGHT/results``: see :mod:`humanjoint.workflow.compare`."""

import sys

from .workflow.compare import main

if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
