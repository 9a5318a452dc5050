"""``python -m studies.sensitivity --out DIR [--duration S] [--workers N | --scheduler ADDR]``:
run the sensitivity sweep and write its report."""

import sys

from studies.sensitivity import main

sys.exit(main())
