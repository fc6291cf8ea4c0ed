"""Argument types the commands share: a mistake is one line naming what was expected (argparse
prints it after the option it belongs to)."""

from __future__ import annotations

import argparse


def whole_number(text: str, least: int) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < least:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {least}, got {n}")
    return n


def positive_int(text: str) -> int:
    return whole_number(text, 1)


def non_negative_int(text: str) -> int:
    return whole_number(text, 0)
