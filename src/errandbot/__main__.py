"""``python -m errandbot`` runs the command line."""

import sys

from errandbot.cli import main

sys.exit(main())
