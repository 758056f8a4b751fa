"""Command-line option types shared by every ``mrdamper`` subcommand.

A bad value makes argparse exit with status 2 and one line naming the
option, before anything is computed or written.
"""

import argparse
import math


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def number(low=-math.inf, strict=False, what="a finite number"):
    """An argparse type: a finite float >= low (> low if ``strict``)."""
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not a number; expected {what}") from None
        if not math.isfinite(value) or value < low or (strict and value == low):
            raise argparse.ArgumentTypeError(f"{text} is outside the allowed "
                                             f"range: expected {what}")
        return value
    return parse


FINITE = number()
NON_NEGATIVE = number(0.0, False, "a finite number >= 0")
POSITIVE = number(0.0, True, "a finite number > 0")


def integer(low, what):
    """An argparse type: a whole number >= low."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not a whole number; expected {what}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{text} is outside the allowed "
                                             f"range: expected {what}")
        return value
    return parse


COUNT = integer(1, "a whole number >= 1")
SEED = integer(0, "a whole number >= 0")
