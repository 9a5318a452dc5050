"""``python -m studies.wear --out DIR [--reuse]``: run the wear study and write its report."""

import sys

from studies.wear import main

sys.exit(main())
