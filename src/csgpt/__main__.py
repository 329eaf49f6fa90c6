import sys

from csgpt.cli import main

sys.exit(main())
