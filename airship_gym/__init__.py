"""airship_gym: a flexible-airship simulator (Li, Nahon & Sharf, AIAA J. 2009) for RL and analysis.

Importing the package is cheap: it pulls in no gymnasium, torch or stable-baselines3 code.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
