"""The core tests run the closed loop of ``bench/closed_loop.py`` (plant, encoders, latency)."""

import os
import sys

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(
    __file__)))), 'bench')
if BENCH not in sys.path:
    sys.path.insert(0, BENCH)
