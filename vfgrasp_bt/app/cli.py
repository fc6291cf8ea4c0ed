"""`vfgrasp`: the command line. Each subcommand lives in `vfgrasp_bt/commands/<name>.py` with
`add_parser(subparsers)` and `run(args) -> int`; `vfgrasp bench NAME` runs
`vfgrasp_bt/bench/<name>.py:main(argv)`.

Exit codes: 0 ok, 1 the user's file is wrong, 2 a run (or a device) failed.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import pkgutil
import sys

from vfgrasp_bt import __version__
from vfgrasp_bt.app import commands
from vfgrasp_bt.core.errors import DependencyNotInstalled, DeviceError, FileProblem, ParameterError

EXIT_OK, EXIT_USER, EXIT_RUN = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """Usage mistakes are the user's: exit 1, not argparse's 2 (which means a run failed here)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(EXIT_USER, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="vfgrasp", description="Behaviour-tree grasp cells for food products.")
    parser.add_argument("--version", action="version", version=f"vfgrasp-bt {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USER
    try:
        return int(args.func(args) or 0)
    except FileProblem as e:
        for p in e.problems:
            print(f"error: {p}", file=sys.stderr)
        return EXIT_USER
    except ParameterError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_USER
    except DependencyNotInstalled as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_RUN
    except DeviceError as e:
        print(f"device error: {e}", file=sys.stderr)
        return EXIT_RUN
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_RUN
    except BrokenPipeError:
        # the reader went away (`vfgrasp explain R | head`): not an error of ours; keep the
        # interpreter from complaining again when it flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
