"""One module per `vfgrasp` subcommand: `add_parser(subparsers)` and `run(args) -> int`."""
