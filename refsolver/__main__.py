import sys

from refsolver.cli import main

sys.exit(main())
