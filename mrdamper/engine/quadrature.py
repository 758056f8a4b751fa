"""Integrals carried as states of the compiled integration: a diagram's
right-hand side with quadratures, filters and watched signals appended.

A run's metrics are integrals (of a signal, of its square, of a filtered
signal's square) and extremes. Integrated as extra states of the same
solve, outside its error control
(:func:`mrdamper.engine.integrator.solve_observed_segment`'s layout), an
integral costs what a state costs: the right-hand side computes the
signal at every stage anyway, and the Runge-Kutta weights integrate it
to the step's own order, where sampling the outputs on every step's dense
output (:mod:`mrdamper.engine.steps`) costs five output evaluations a
step.

:class:`Quadrature` says what to carry, as outputs of the diagram (their
indices): ``integrands`` (an output and a power, 1 or 2), ``filters``
(a strictly proper linear filter of an output in modal form, its
output's square integrated), ``watched`` (outputs whose values at each
stage the right-hand side writes, so the step's ends are read from its
first and last stages for free). The state is then

    [the diagram's states | the filters' modes | the integrals | watched]

:func:`quadrature_rhs` prints that right-hand side as one function of
the diagram's own schedule, by its module's printer
(:class:`mrdamper.engine.schedules.SchedulePrinter`, the emitter's numba
dialect): the diagram's rhs steps, then the output steps the integrands
need that the rhs does not compute, then one statement per extra entry
(a sum for a mode, a product for a square).

A filter's modes are states the rhs reads, integrated without error
control, so they are exact only while the steps are short beside the
filter's fastest mode (:meth:`Quadrature.fastest_rate`): the run's steps
are bounded by :attr:`Quadrature.max_step`. Where the solver's own steps
are shorter (a random road at the ride's tolerances) the steps, and the
states, are the plain run's bit for bit; where the bound binds (the
smooth tail after a bump) they are shorter than the plain run's, and the
states agree with it to the solver's tolerance.
"""

from dataclasses import dataclass

import numpy as np

from mrdamper.printing import schedule as s


@dataclass(frozen=True)
class ModalFilter:
    """A strictly proper filter with distinct poles of output ``source``,
    as its modes zeta_m' = p_m zeta_m + a (a conjugate pair taken once,
    ``factors`` 2 for it): output sum_m factor_m Re(r_m zeta_m)."""
    source: int
    poles: tuple
    residues: tuple
    factors: tuple

    @property
    def nstates(self):
        return sum(2 if complex(p).imag != 0 else 1 for p in self.poles)


@dataclass(frozen=True)
class Quadrature:
    """What a compiled run carries besides its states (outputs by index):
    ``integrands`` ((output, power) pairs), ``filters``
    (:class:`ModalFilter` s) and ``watched`` (outputs); ``max_step``, the
    longest step the filters' modes, outside the error control, are
    integrated over (s): the run's step bound where it is shorter."""
    integrands: tuple = ()
    filters: tuple = ()
    watched: tuple = ()
    max_step: float = float("inf")

    def layout(self, n):
        """(nc, ns, ni, total) for a diagram of ``n`` states: the
        integrator's layout and the state's length."""
        ns = n + sum(f.nstates for f in self.filters)
        ni = ns + len(self.integrands) + len(self.filters)
        return n, ns, ni, ni + len(self.watched)

    def fastest_rate(self):
        """The largest |p| over the filters' poles (1/s), 0 without."""
        return max((abs(complex(p)) for f in self.filters for p in f.poles),
                   default=0.0)


def _needed_steps(compiled, combos):
    """The output steps of ``compiled`` that the sums ``combos`` need and
    its rhs does not run, in schedule order."""
    from mrdamper.engine.schedules import needed_steps
    written = {int(i) for step in compiled.rhs_steps if step.kind == "output"
               for i in compiled.leaves[step.leaf].outputs}
    return needed_steps(compiled, combos, written)


def quadrature_source(native, quadrature):
    """The module (source) whose ``rhs(t, x, p, dx)`` is ``native``'s
    (a :class:`mrdamper.engine.codegen.NativeSystem`) with
    ``quadrature``'s entries appended (the module docstring)."""
    from mrdamper.engine.schedules import output_combos
    compiled, printer = native.compiled, native.printer
    combos = output_combos(compiled)
    n = compiled.nstates
    nc, ns, ni, _ = quadrature.layout(n)
    used = sorted({k for k, _ in quadrature.integrands}
                  | {f.source for f in quadrature.filters}
                  | set(quadrature.watched))
    statements = list(printer.statements(
        list(compiled.rhs_steps)
        + _needed_steps(compiled, [combos[k] for k in used])))
    statements += [s.Assign((s.Name(f"out{k}_"),),
                            printer.combination(combos[k])) for k in used]
    at, integral = n, ns
    for f in quadrature.filters:
        source, terms = s.Name(f"out{f.source}_"), []
        for p, r, g in zip(f.poles, f.residues, f.factors):
            p, r = complex(p), complex(r)
            u = s.Element("x", at)
            if p.imag != 0:
                v = s.Element("x", at + 1)
                statements += [
                    s.Assign((s.Element("dx", at),), s.Sum((
                        (p.real, u), (-p.imag, v), (1.0, source)))),
                    s.Assign((s.Element("dx", at + 1),), s.Sum((
                        (p.imag, u), (p.real, v))))]
                terms += [(g * r.real, u), (-(g * r.imag), v)]
                at += 2
            else:
                statements.append(s.Assign((s.Element("dx", at),), s.Sum((
                    (p.real, u), (1.0, source)))))
                terms.append((g * r.real, u))
                at += 1
        weighted = s.Name("out_w")
        statements += [s.Assign((weighted,), s.Sum(tuple(terms))),
                       s.Assign((s.Element("dx", integral),),
                                s.Dot(((weighted, weighted),)))]
        integral += 1
    for k, power in quadrature.integrands:
        if power not in (1, 2):
            raise ValueError(f"integrands: power {power!r} of output {k}; "
                             f"allowed 1 or 2")
        value = s.Name(f"out{k}_")
        statements.append(s.Assign((s.Element("dx", integral),), value
                                   if power == 1 else
                                   s.Dot(((value, value),))))
        integral += 1
    statements += [s.Assign((s.Element("dx", ni + j),), s.Name(f"out{k}_"))
                   for j, k in enumerate(quadrature.watched)]
    lines = printer.function(s.Function("rhs", ("t", "x", "p", "dx"),
                                        tuple(statements)))
    return "\n".join(printer.preamble + [""] + lines) + "\n"


_RHS = {}


def quadrature_rhs(native, quadrature):
    """``native``'s right-hand side with ``quadrature``'s entries (the
    module docstring), compiled (a numba dispatcher of
    :data:`mrdamper.engine.integrator.KERNEL`'s type), one per source."""
    from mrdamper.engine.codegen import (NotCompilable, compiled_kernel,
                                         compiled_module)
    source = quadrature_source(native, quadrature)
    if source not in _RHS:
        try:
            _, module = compiled_module(source, native.printer.kernels,
                                        prefix="mrdamper_quadrature")
            compiled_kernel(module.rhs)
        except Exception as err:
            raise NotCompilable(f"its generated code with integrals does "
                                f"not compile: {err}") from None
        # the leaves run in Python are called from the diagram's own
        # table, which its runs fill (codegen.NativeSystem.pack)
        module.PY = native.python_calls
        _RHS[source] = module.rhs
    return _RHS[source]


def modal_filter(source, poles, residues, factors):
    """A :class:`ModalFilter` from arrays (numbers as plain Python)."""
    return ModalFilter(int(source), tuple(complex(p) for p in poles),
                       tuple(complex(r) for r in residues),
                       tuple(float(g) for g in np.asarray(factors)))
