"""Old name of :mod:`studies.wear` (imports, ``python -m studies.wear_study``): the same module object, so patching either patches both."""

import sys

import studies.wear

if __name__ == "__main__":
    sys.exit(studies.wear.main())
sys.modules[__name__] = studies.wear
