"""``python -m airship_gym.benchmark <command> [options]``: evaluate, train, results, sweep,
headroom."""

from __future__ import annotations

import sys

from airship_gym.benchmark.commands import COMMANDS


def main(argv=None) -> int:
    if argv is None:                 # a program: the benchmark's numerics (airship_gym.numerics)
        from airship_gym.numerics import run_portable

        run_portable("python -m airship_gym.benchmark")
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in COMMANDS:
        print(f"usage: python -m airship_gym.benchmark {{{','.join(COMMANDS)}}} [options]; "
              "<command> --help for its options", file=sys.stderr)
        return 0 if argv and argv[0] in ("-h", "--help") else 2
    return COMMANDS[argv[0]](argv[1:])


if __name__ == "__main__":
    raise SystemExit(main())
