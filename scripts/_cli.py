"""Command-line parsing shared by the scripts: one argparse option per field of an arguments
dataclass (CleanRL style); a bool field becomes a flag pair ``--name`` / ``--no-name``."""

from __future__ import annotations

import argparse
import dataclasses


def parse_args(cls, argv=None, description: str = ""):
    """An instance of the dataclass ``cls`` from the command line."""
    ap = argparse.ArgumentParser(description=description)
    for f in dataclasses.fields(cls):
        if isinstance(f.default, bool):
            ap.add_argument(f"--{f.name}", action=argparse.BooleanOptionalAction,
                            default=f.default)
        else:
            ap.add_argument(f"--{f.name}", type=type(f.default), default=f.default)
    return cls(**vars(ap.parse_args(argv)))
