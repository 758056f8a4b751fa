"""What a damper model is, beside the thesis's two: one
:class:`DamperModel` per module of :mod:`mrdamper.models`, data only (no
block is imported here, so that the constants, the diagrams and the
identification all read it without an import cycle)."""

from dataclasses import dataclass, field
from types import MappingProxyType


#: The search box of a friction state's rate rho, and of the state w at
#: the first sample (w' = rho (xdot - |xdot| w),
#: :func:`mrdamper.blocks.friction.friction_state`, which the friction models
#: share).
FRICTION_RATE = (0.0, 5.0, "the friction state's rate rho from 1 to 1e5 "
                           "1/m")
FRICTION_STATE = (-1.0, 1.0, "the friction state w, at most 1 in size "
                             "from rest")


def frozen(mapping):
    """A read-only copy of ``mapping``."""
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True)
class DamperModel:
    """A damper model: its force block wired behind the command filter of
    Eq 2.4 (:func:`mrdamper.diagrams.reviewed.reviewed_damper`), its parameters
    and
    how it is fitted.

    Attributes
    ----------
    key : str
        The name a parameter file, ``--model`` and the reports use.
    title : str
        One line, for help texts and reports.
    source : str
        The paper the form is from, and what the project checked of it.
    block : str
        ``"module:function"`` of the builder of its force block (inputs
        ``u`` and the motion, and the states of :attr:`states`; output
        ``F``).
    motion : tuple of str
        The motion signals the damper takes, of ``x``, ``xdot``, ``xddot``.
    defaults : mapping
        Every parameter and the value a run without ``--params`` takes
        (SI; per unit of command for a ``b`` slope).
    units : mapping
        Each parameter's unit as simulated (a slope per A, per V for a
        driver voltage), but those every model shares (``f0``, ``eta``).
    ranges : mapping
        Parameter -> ``("at_least", low)`` or ``("above", low)``; any
        other parameter may be any finite number.
    linear : tuple of str
        The parameters the force is linear in, once the searched ones are
        given: solved by least squares in a fit (variable projection).
    searched : mapping
        The searched unknowns of a fit -> (low, high, description) of the
        box they are searched in: ``log10_NAME`` searches log10 of the
        parameter NAME, another name the parameter itself.
    free : tuple of str
        The linear parameters of either sign (the others are >= 0).
    states : tuple of str
        ``"module:function"`` of the builders of the blocks whose states
        the force block reads beside u (a friction state).
    initial : mapping
        The states beside u a fit may estimate at the first sample ->
        (low, high, description), in the diagram's order.
    offset : tuple, optional
        (name, function of the parameters) of a combination reported
        beside the fit (a spring's rest position, x0 = -f0 / k).
    fit_rank : int
        The order of its fit in the measured study (the longest first).
    """
    key: str
    title: str
    source: str
    block: str
    motion: tuple
    defaults: object
    units: object
    ranges: object
    linear: tuple
    searched: object
    fit_rank: int
    free: tuple = ("f0",)
    states: tuple = ()
    initial: object = field(default_factory=lambda: frozen({}))
    offset: tuple = None

    def scheduled(self):
        """The (offset, slope) pairs of its command-dependent coefficients
        (``NAMEa``/``NAMEb``, ``NAME_a``/``NAME_b``; a constant term's
        slope ``p0b`` with f0), affine in the filtered
        command as Eq 2.3 writes the Bouc-Wen model's."""
        pairs = []
        for name in self.defaults:
            if name == "p0b":
                pairs.append(("f0", name))
            elif name.endswith("b") and name[:-1] + "a" in self.defaults:
                pairs.append((name[:-1] + "a", name))
        return tuple(pairs)
