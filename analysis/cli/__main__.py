"""``python -m wheelhop.analysis.cli``."""

import sys

from wheelhop.analysis.cli.main import main

sys.exit(main())
