import sys

from reduce.cli import main

sys.exit(main())
