"""Makes tests/ importable, so that the NumPy oracle (tests/oracle) can be imported as `oracle`."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
