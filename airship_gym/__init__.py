"""airship_gym: a flexible-airship simulator (Li, Nahon & Sharf, AIAA J. 2009) for RL and analysis.

Importing the package is cheap: it pulls in no gymnasium, torch or stable-baselines3 code.
"""

from airship_gym import _numba_cache

__version__ = "0.1.0"

_numba_cache.check()     # stale compiled code must never run (see _numba_cache)

__all__ = ["__version__"]
