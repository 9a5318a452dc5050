"""``python -m studies.controllers --out DIR [--quick]``: run the controller-design study and write
its report."""

import sys

from studies.controllers import main

sys.exit(main())
