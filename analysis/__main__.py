import sys

from exo_drake.analysis.cli import main

sys.exit(main())
