"""Parameter identification: fit a damper model's Table 3.1 column to a
recorded trace of displacement, current and force (Section 3.5).

The thesis takes its parameters from an identification done elsewhere
(Talatahari et al. 2012). Here a trace ``t, x, i, F`` (and ``xdot``, else
derived from ``x``) drives the project's own damper diagram
(:func:`mrdamper.diagrams.recorded.recorded_damper`: the damper of Fig 3.11 or
3.19
fed by a playback of the samples: the motion by a cubic spline, the
commanded current held from each sample to the next unless told to join
it linearly), and the parameters are those that make the simulated force
match the measured one in least squares. No model equation is written
here: every force and state comes from the diagram.

The runs start from rest at the first sample. A trace cut from a running
test does not: its state there (the filtered current u, z, and the
modified model's y) is then searched too, in a local stage after the fit
from rest (:func:`identify`'s ``initial_state``).

What a force trace can determine
--------------------------------
The force is unchanged when the hysteretic variable is rescaled,
z -> s z with alpha -> alpha / s, A -> A s, beta -> beta s^(1-n),
gamma -> gamma s^(1-n) (for n = 2 the notes' (alpha/s, A s, beta/s,
gamma/s)), for both models: z enters the force only through alpha z, and
Eq 2.2 keeps its form. So a trace determines only the combinations
alpha * z_max, alpha * A, beta / gamma and A^(n-1) (beta + gamma)
(:data:`INVARIANTS`), plus every other parameter. The fit is made in the
representative with z_max = 1 and reported with ``A`` held at a fixed value
(Table 3.1's A of the model unless told otherwise): a convention, not a
measurement, and every output says so.

Method: variable projection
---------------------------
Given the filtered current u(t) and z(t) (which depend only on eta and on
A, beta, gamma, n), the Bouc-Wen force of Eq 2.1 is linear in
(alpha_a, alpha_b, c0a, c0b, k0a, k0b). In the modified model the internal
dynamics of Eq 2.7 are homogeneous of degree zero in (alpha, c0, c1, k0)
together, so scaling all seven of alpha_a, alpha_b, c0a, c0b, c1a, c1b, k0
by one factor leaves y and z unchanged and scales c1 ydot: the force
F = c1 ydot + k1 (x - x0) is linear in that common scale (carried by c1a)
and in k1. Those linear parameters are solved by bounded linear least
squares (``scipy.optimize.lsq_linear``, every coefficient >= 0) inside the
search over the rest. The regressor columns are themselves outputs of the
diagram: the force evaluated, at the simulated states, with one linear
parameter set to 1 and the others to 0 (:meth:`Problem.regressors`).

The nonlinear search runs on log10 of the hysteresis rate
A_c = (A^(n-1) (beta + gamma))^(1/n) (1/m: the reciprocal of the yield
displacement), log10 (1 + beta / gamma), log10 eta, n when fitted, and, for
the modified model, log10 of each of the other six coefficients divided by
c1a. A seeded global stage (a scrambled Sobol sample of the physical box,
evaluated in parallel through :func:`mrdamper.studies.sweep.sweep`; for the
modified model, seeds built from a Bouc-Wen fit of the same trace) is
followed by ``scipy.optimize.least_squares`` (trust region, bounded) from
the best starts, with a finite-difference Jacobian evaluated in parallel.

Confidence comes from the Jacobian of the residual with respect to every
fitted parameter at the optimum: covariance sigma^2 (J^T J)^+, with sigma^2
the residual variance, carried to the reported parameters and invariant
combinations by the delta method. It assumes white measurement noise; for a
model fitted to another model's output (Bouc-Wen to the modified model) it
only indicates which parameters the data pin down. A parameter whose
standard error exceeds :data:`UNDETERMINED_RELATIVE_STD` of its value is
reported as not determined by the data.

Modules
-------
- :mod:`.trace`: the trace identified from (read through
  :mod:`mrdamper.files.recordings`, or simulated by the project's diagram);
- :mod:`.excitation`: the design of an identification excitation;
- :mod:`.model`: the parameterisation and the variable projection through
  the diagram;
- :mod:`.search`: the global and local stages, :func:`identify`;
- :mod:`.fit`: the result, its confidence and its summary;
- :mod:`.study`: identification at work, for ``mrdamper reproduce``.
"""

from mrdamper.studies.identification.fit import Fit
from mrdamper.studies.identification.model import (FITTED, INVARIANTS,
                                                   invariants, rescale)
from mrdamper.studies.identification.search import identify
from mrdamper.studies.identification.trace import (FIT_SOLVER, Trace,
                                                   TraceError, read_trace,
                                                   simulated_trace)

__all__ = ["FIT_SOLVER", "FITTED", "Fit", "INVARIANTS", "Trace", "TraceError",
           "identify", "invariants", "read_trace", "rescale",
           "simulated_trace"]
