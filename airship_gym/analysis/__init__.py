"""Offline analysis: modal summary (and, in later issues, trim, linearisation, stability)."""
