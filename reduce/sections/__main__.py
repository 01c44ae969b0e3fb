"""``python -m reduce.sections SPEC.toml``."""

import sys

from reduce.sections.cli import main

sys.exit(main())
