"""Old name of :mod:`studies.control` (imports, ``python -m studies.control_study``): the same module object, so patching either patches both."""

import sys

import studies.control

if __name__ == "__main__":
    sys.exit(studies.control.main())
sys.modules[__name__] = studies.control
