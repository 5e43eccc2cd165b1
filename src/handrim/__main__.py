import sys

from handrim.cli import main

sys.exit(main())
