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


def _bounded(convert, noun, low, strict, what):
    """An argparse type: ``convert(text)``, finite and >= low (> low if
    ``strict``), else an error naming the expected range."""
    def parse(text):
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {noun}; expected {what}") from None
        if not math.isfinite(value) or value < low or (strict and value == low):
            raise argparse.ArgumentTypeError(f"{text} is outside the allowed "
                                             f"range: expected {what}")
        return value
    return parse


def number(low=-math.inf, strict=False, what="a finite number"):
    """An argparse type: a finite float >= low (> low if ``strict``)."""
    return _bounded(float, "a number", low, strict, what)


def integer(low, what):
    """An argparse type: a whole number >= low."""
    return _bounded(int, "a whole number", low, False, what)


FINITE = number()
NON_NEGATIVE = number(0.0, False, "a finite number >= 0")
POSITIVE = number(0.0, True, "a finite number > 0")
COUNT = integer(1, "a whole number >= 1")
SEED = integer(0, "a whole number >= 0")
