"""`python -m granwaves ...`: the same as the `granwaves` command."""

import sys

from granwaves.cli import main

if __name__ == "__main__":
    sys.exit(main())
