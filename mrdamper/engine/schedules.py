"""What a diagram's schedule is printed as: :class:`PrintedSchedule`, the
module numba compiles with the numbers it is run with (what the C printer,
:mod:`mrdamper.engine.cprinter`, prints again), and
:class:`SchedulePrinter`, what prints the schedule's steps for another
function of the same diagram (:mod:`mrdamper.engine.quadrature`). Both are
made by :mod:`mrdamper.engine.codegen`.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class SchedulePrinter:
    """What prints a diagram's schedule as numba code, for another function
    of the same diagram (:mod:`mrdamper.engine.quadrature`'s right-hand
    side with integrals): ``preamble``, the module's lines before its
    functions; ``steps(steps)``, the lines of schedule steps
    (:attr:`mrdamper.engine.fastpath.FlatSystem.rhs_steps`' kind); and
    ``combination(combo)``, the expression of a sum {signal index: gain};
    ``kernels``, the block functions the code calls (for the digest)."""
    preamble: list
    steps: object
    combination: object
    kernels: tuple


@dataclass(frozen=True)
class PrintedSchedule:
    """A diagram's schedule as printed for numba (:func:`printed_schedule`),
    what the C printer (:mod:`mrdamper.engine.cprinter`) prints again.

    Attributes
    ----------
    source : str
        The module numba compiles (``rhs``, ``probe``, ``output``).
    nx, np, ng, ny : int
        The sizes of the states, of the packed vector ``p``, of the probes
        and of the outputs.
    p : numpy.ndarray
        ``p`` packed for the parameters and inputs given.
    labels : dict
        Offset in ``p`` -> what the number there is
        (``"leaf.path.param"``).
    u_offset : int
        Where the diagram's inputs sit in ``p`` (one number each).
    """
    source: str
    nx: int
    np: int
    ng: int
    ny: int
    p: object
    labels: dict
    u_offset: int
