"""Old name of :mod:`studies.controllers` (imports, ``python -m studies.controller_design``): the same module object, so patching either patches both."""

import sys

import studies.controllers

if __name__ == "__main__":
    sys.exit(studies.controllers.main())
sys.modules[__name__] = studies.controllers
