import sys

from m2r.cli import main

sys.exit(main())
