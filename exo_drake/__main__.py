import sys

from exo_drake.cli import main

sys.exit(main())
