"""``python -m wrprofile``."""
import sys

from wrprofile.cli import main

sys.exit(main())
