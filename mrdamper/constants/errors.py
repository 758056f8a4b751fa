"""The one way for bad input to fail.

Every error a user's input can cause (an option out of range, a parameter
outside its physical range, a bad trace or parameter file) is an
:class:`InputError`; the command line catches it in one place
(:func:`mrdamper.cli.main`), prints one line naming the option, file or
parameter, and exits with status 2 before any output is written.
"""


def one_line(err):
    """An exception's message as one line (its whitespace, newlines
    included, collapsed), or its type's name when it has none: how a
    library's error is quoted inside the one line bad input gets."""
    return " ".join(str(err).split()) or type(err).__name__


class InputError(ValueError):
    """Bad input: the message says what is wrong and what is allowed."""


class CommandError(InputError):
    """An option of a command that cannot be used; the message starts
    with ``argument --option:``."""


class ViewerError(Exception):
    """A Rerun viewer that ``--spawn`` could not start, ``--connect`` could
    not reach, or that stopped receiving a run: one line, no traceback
    (exit status 2 before the run, as bad input; 1 after it)."""
