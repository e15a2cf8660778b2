"""``python -m vbs_gym``: the ``vbs-gym`` command line."""

import sys

from .cli import main

sys.exit(main())
