"""docs/env_cards.md is what the code gives (scripts/env_card.py --check)."""

from _inprocess import run_script


def test_env_cards_are_up_to_date():
    run_script("env_card", "--check")          # exit 0, else: run scripts/env_card.py
