"""``python -m studies.control --out DIR [--quick]``: run the control study and write its
report."""

import sys

from studies.control import main

sys.exit(main())
