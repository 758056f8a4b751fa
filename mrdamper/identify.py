"""Parameter identification: fit a damper model's Table 3.1 column to a
recorded trace of displacement, current and force (Section 3.5; issue 7).

The thesis takes its parameters from an identification done elsewhere
(Talatahari et al. 2012). Here a trace ``t, x, i, F`` (and ``xdot``, else
derived from ``x``) drives the project's own damper diagram
(:func:`diagrams.recorded.recorded_damper`: the damper of Fig 3.11 or 3.19
fed by a playback of the samples), and the parameters are those that make
the simulated force match the measured one in least squares. No model
equation is written here: every force and state comes from the diagram.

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
evaluated in parallel through :func:`mrdamper.sweep.sweep`; for the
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
"""

import csv
import json
import math
import sys
import time
import hashlib
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import optimize
from scipy.stats import qmc

from blocks.dynamics import hysteresis_bound
from blocks.sources import sampled_reversals, sampled_steps
from diagrams.models import MODELS
from diagrams.recorded import SMOOTH, recorded_damper
from mrdamper.fastpath import compile_system
from mrdamper.files import write_text
from mrdamper.simulation import Scenario, SimulationError, Solver, simulate
from mrdamper.sweep import default_workers, sweep
from mrdamper.thesis import TABLE_3_1
from mrdamper.validation import ParameterError, validate_params

#: Fewest samples a trace may have.
MIN_SAMPLES = 50

#: Time steps may differ from the trace's mean step by this fraction of it.
UNIFORM_STEP_TOLERANCE = 1e-3

#: Standard error, relative to the value, above which a parameter is
#: reported as not determined by the data.
UNDETERMINED_RELATIVE_STD = 0.1

#: Solver of the fitting runs: LSODA at rtol = 1e-8, atol = 1e-10 and the
#: project's step bound. On a 10 s, 0-5 A multi-sine trace at 1 kHz
#: (:func:`rich_excitation`) it moves the force by at most 2e-5 N (bw) and
#: 3e-5 N (mbw) from the default solver's (rtol = atol = 1e-10), and
#: costs 0.17 s and 0.31 s a run (measured).
FIT_SOLVER = Solver("LSODA", rtol=1e-8, atol=1e-10, max_step=0.01)

#: Parameters of each model the fit determines, in Table 3.1's order.
FITTED = {
    "bw": ("alpha_a", "alpha_b", "c0a", "c0b", "k0a", "k0b", "gamma", "beta",
           "A", "n", "eta"),
    "mbw": ("alpha_a", "alpha_b", "c0a", "c0b", "c1a", "c1b", "k0", "k1",
            "gamma", "beta", "A", "n", "eta"),
}

#: Units of every parameter as simulated (SI; z dimensionless).
UNITS = {"alpha_a": "N", "alpha_b": "N/A", "c0a": "N s/m", "c0b": "N s/m/A",
         "c1a": "N s/m", "c1b": "N s/m/A", "k0a": "N/m", "k0b": "N/m/A",
         "k0": "N/m", "k1": "N/m", "gamma": "1/m^n", "beta": "1/m^n",
         "A": "-", "n": "-", "eta": "1/s", "x0": "m"}

#: The scale-free combinations a force trace determines (see the module
#: docstring), with their units.
INVARIANTS = {
    "alpha_a*z_max": "N", "alpha_b*z_max": "N/A",
    "alpha_a*A": "N", "alpha_b*A": "N/A",
    "beta/gamma": "-", "A^(n-1)*(beta+gamma)": "1/m^n",
}

#: The coefficients of each model that depend on the current, as
#: (offset, slope) pairs of Eq 2.3 / Eq 2.8.
SCHEDULED = {"bw": (("alpha_a", "alpha_b"), ("c0a", "c0b"), ("k0a", "k0b")),
             "mbw": (("alpha_a", "alpha_b"), ("c0a", "c0b"), ("c1a", "c1b"))}

#: Search box of the nonlinear parameters (physical ranges): name ->
#: (low, high, description).
BOX = {
    "log10_A_c": (1.0, 5.0, "hysteresis rate A_c = (A^(n-1) (beta + gamma))"
                            "^(1/n) from 10 to 1e5 1/m"),
    "log10_1+beta/gamma": (-1.0, math.log10(21.0), "beta / gamma from -0.9 "
                                                   "to 20"),
    "log10_eta": (0.0, 4.0, "eta from 1 to 1e4 1/s"),
    "n": (1.0, 4.0, "n from 1 to 4"),
    # Modified model: coefficients relative to c1a (alpha at z_max = 1).
    "log10_alpha_a/c1a": (-6.0, 1.0, "alpha_a z_max / c1a, m/s"),
    "log10_alpha_b/c1a": (-8.0, 1.0, "alpha_b z_max / c1a, m/s/A"),
    "log10_c0a/c1a": (-6.0, 1.0, "c0a / c1a"),
    "log10_c0b/c1a": (-8.0, 1.0, "c0b / c1a, 1/A"),
    "log10_c1b/c1a": (-8.0, 1.0, "c1b / c1a, 1/A"),
    "log10_k0/c1a": (-12.0, 2.0, "k0 / c1a, 1/s"),
}

#: Coefficients of the modified model searched relative to c1a.
MBW_RATIOS = ("alpha_a", "alpha_b", "c0a", "c0b", "c1b", "k0")

#: Finite-difference step of each nonlinear parameter (log10 units, or
#: absolute for n): large against the solver's error (rtol 1e-8), small
#: against the curvature. Measured on the modified model fitted to a noisy
#: trace of Table 3.1's column: with 1e-3 the local fit stalls (xtol) at
#: an RMS error 6e-4 N above the true parameters' (c1a 3.8 standard errors
#: off); with 1e-4 it ends below theirs, every parameter within 2 standard
#: errors.
FD_STEP = 1e-4


class TraceError(ValueError):
    """A trace (or CSV file) that cannot be identified from; the message
    names the row or column."""


class ParamsFileError(ValueError):
    """A parameter file that cannot be read back; the message names the
    file and the key."""


# ---------------------------------------------------------------------------
# Traces
# ---------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Trace:
    """A recorded (or simulated) trace to identify from.

    Attributes
    ----------
    t : ndarray
        Sample times (s), uniformly spaced and increasing.
    x, xdot : ndarray
        Piston displacement (m) and velocity (m/s).
    i : ndarray
        Commanded current (A).
    F : ndarray
        Measured force (N).
    source : str
        Where it came from, for messages.
    """
    t: np.ndarray
    x: np.ndarray
    xdot: np.ndarray
    i: np.ndarray
    F: np.ndarray
    source: str = "trace"

    @classmethod
    def from_arrays(cls, t, x, i, F, xdot=None, source="trace"):
        """A checked trace; ``xdot`` is derived from ``x``
        (``numpy.gradient``, second order) when not given.

        Raises
        ------
        TraceError
            Naming the sample and signal at fault.
        """
        columns = {"t": t, "x": x, "i": i, "F": F}
        if xdot is not None:
            columns["xdot"] = xdot
        arrays = {k: np.asarray(v, dtype=float).reshape(-1)
                  for k, v in columns.items()}
        count = len(arrays["t"])
        for name, values in arrays.items():
            if len(values) != count:
                raise TraceError(f"{source}: column {name!r} has "
                                 f"{len(values)} samples, 't' has {count}")
            bad = np.flatnonzero(~np.isfinite(values))
            if len(bad):
                raise TraceError(f"{source}: sample {bad[0]}, column "
                                 f"{name!r}: {values[bad[0]]!r} is not a "
                                 f"finite number")
        check_times(arrays["t"], source, lambda k: f"sample {k}")
        if "xdot" not in arrays:
            arrays["xdot"] = np.gradient(arrays["x"], arrays["t"],
                                         edge_order=2)
        return cls(arrays["t"], arrays["x"], arrays["xdot"], arrays["i"],
                   arrays["F"], source)

    @property
    def duration(self):
        return float(self.t[-1] - self.t[0])

    def signals(self):
        """The recorded inputs of the damper, by signal name."""
        return {"i": self.i, "x": self.x, "xdot": self.xdot}

    def breakpoints(self):
        """Restart times (from the first sample): the velocity's sign
        changes and the ends of every jump of the current."""
        times = self.t - self.t[0]
        return tuple(np.concatenate([
            sampled_reversals(times, self.xdot, cubic="xdot" in SMOOTH),
            sampled_steps(times, self.i)]))

    def scenario(self, solver=FIT_SOLVER, name=None):
        """The :class:`mrdamper.simulation.Scenario` of a run over this
        trace: no constant inputs, output times on the trace's samples
        (from 0 at the first sample), restarts at :meth:`breakpoints`.

        The scenario also restarts at the reversals of its (unused) sine
        excitation; a restart never costs accuracy.
        """
        count = len(self.t)
        return Scenario(name or f"identify/{self.source}", inputs={},
                        duration=self.duration,
                        samples_per_second=(count - 1) / self.duration,
                        edges=self.breakpoints(), solver=solver)

    def diagram(self, model, params=None):
        """The damper ``model`` driven by this trace's x, xdot and i."""
        return recorded_damper(model, self.t - self.t[0], self.signals(),
                               params)

    def constant_current(self):
        """The current's value if it never changes, else None."""
        low, high = float(np.min(self.i)), float(np.max(self.i))
        return low if high - low <= 1e-9 * max(1.0, abs(high)) else None


def check_times(t, source, where):
    """Raise :class:`TraceError` unless ``t`` has at least
    :data:`MIN_SAMPLES` strictly increasing, uniformly spaced times;
    ``where(k)`` names sample ``k`` in the message."""
    if len(t) < MIN_SAMPLES:
        raise TraceError(f"{source}: {len(t)} samples; identification needs "
                         f"at least {MIN_SAMPLES}")
    steps = np.diff(t)
    bad = np.flatnonzero(~(steps > 0))
    if len(bad):
        k = bad[0] + 1
        raise TraceError(f"{source}: {where(k)}, column 't': time {t[k]:g} "
                         f"does not increase (previous {t[k - 1]:g}); time "
                         f"must be strictly increasing")
    mean = (t[-1] - t[0]) / (len(t) - 1)
    bad = np.flatnonzero(np.abs(steps - mean) > UNIFORM_STEP_TOLERANCE * mean)
    if len(bad):
        k = bad[0] + 1
        raise TraceError(f"{source}: {where(k)}, column 't': time step "
                         f"{steps[bad[0]]:g} s differs from the trace's mean "
                         f"step {mean:g} s; identification needs uniformly "
                         f"sampled data")


#: Columns a CSV trace must have; ``xdot`` is optional.
CSV_COLUMNS = ("t", "x", "i", "F")


def read_trace(path):
    """Read a CSV trace: a header row naming at least the columns ``t, x, i,
    F`` (optionally ``xdot``; others are ignored), then one row per sample.

    Raises
    ------
    TraceError
        One line naming the file and the row (data rows counted from 1,
        with the file's line number) or the column at fault.
    """
    source = str(path)
    try:
        with open(path, newline="", encoding="utf-8") as f:
            lines = [(n, row) for n, row in enumerate(csv.reader(f), start=1)
                     if row and any(cell.strip() for cell in row)]
    except (OSError, UnicodeDecodeError, csv.Error) as err:
        raise TraceError(f"{source}: cannot be read: {err}") from None
    if not lines:
        raise TraceError(f"{source}: empty file; expected a header row with "
                         f"the columns {','.join(CSV_COLUMNS)}")
    header = [cell.strip() for cell in lines[0][1]]
    missing = [c for c in CSV_COLUMNS if c not in header]
    if missing:
        raise TraceError(f"{source}: missing column {missing[0]!r} (the "
                         f"header has {','.join(header)}; needed: "
                         f"{','.join(CSV_COLUMNS)}, optionally xdot)")
    wanted = list(CSV_COLUMNS) + (["xdot"] if "xdot" in header else [])
    index = {c: header.index(c) for c in wanted}
    rows = lines[1:]

    def where(k):
        return f"row {k + 1} (line {rows[k][0]})"

    data = np.empty((len(rows), len(wanted)))
    for k, (lineno, row) in enumerate(rows):
        if len(row) != len(header):
            raise TraceError(f"{source}: {where(k)} has {len(row)} cells, "
                             f"the header {len(header)}")
        for j, column in enumerate(wanted):
            cell = row[index[column]].strip()
            try:
                value = float(cell)
            except ValueError:
                raise TraceError(f"{source}: {where(k)}, column {column!r}: "
                                 f"{cell!r} is not a number") from None
            if not math.isfinite(value):
                raise TraceError(f"{source}: {where(k)}, column {column!r}: "
                                 f"{cell!r} is not a finite number")
            data[k, j] = value
    if len(rows) < MIN_SAMPLES:
        raise TraceError(f"{source}: {len(rows)} data rows; identification "
                         f"needs at least {MIN_SAMPLES}")
    check_times(data[:, 0], source, where)
    columns = dict(zip(wanted, data.T))
    return Trace.from_arrays(columns["t"], columns["x"], columns["i"],
                             columns["F"], columns.get("xdot"), source)


def rich_excitation(duration=10.0, rate=1000, seed=0,
                    amplitudes_m=(0.02, 0.008, 0.003),
                    frequencies_hz=(0.4, 1.3, 2.9),
                    levels_A=(0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0,
                              4.5, 5.0), hold_s=0.5):
    """An identification excitation: a sum of sines in x (several
    amplitudes and frequencies, so the trace has large and small strokes,
    fast and slow reversals) and a commanded current stepped through
    shuffled levels.

    Parameters
    ----------
    duration : float
        Seconds.
    rate : int
        Samples per second.
    seed : int
        Seeds the phases of the sines and the order of the levels.
    amplitudes_m, frequencies_hz : sequence of float
        x = sum_k X_k sin(2 pi f_k t + phi_k) (m).
    levels_A : sequence of float
        Current levels, each held ``hold_s`` seconds, in a shuffled order
        (repeated as needed).

    Returns
    -------
    dict
        ``t``, ``x``, ``xdot`` (exact derivative of x) and ``i``, sampled.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(duration * rate)) + 1) / rate
    omega = 2 * np.pi * np.asarray(frequencies_hz, dtype=float)[:, None]
    amplitude = np.asarray(amplitudes_m, dtype=float)[:, None]
    phase = rng.uniform(0, 2 * np.pi, size=(len(omega), 1))
    x = np.sum(amplitude * np.sin(omega * t + phase), axis=0)
    xdot = np.sum(amplitude * omega * np.cos(omega * t + phase), axis=0)
    blocks = int(np.ceil(duration / hold_s)) + 1
    order = np.concatenate([rng.permutation(levels_A)
                            for _ in range(blocks // len(levels_A) + 1)])
    i = order[np.minimum((t / hold_s).astype(int), len(order) - 1)]
    return {"t": t, "x": x, "xdot": xdot, "i": i}


def simulated_trace(model, signals, params=None, noise_N=0.0, seed=0,
                    solver=None, source=None):
    """A trace made by the project's own model: ``signals`` (``t``, ``x``,
    ``xdot``, ``i``) drive the damper diagram with ``params`` (Table 3.1's
    column by default), plus white Gaussian force noise of ``noise_N`` N
    RMS.

    Returns
    -------
    Trace
    """
    name = source or f"simulated {model}"
    t = np.asarray(signals["t"], dtype=float)
    clean = Trace.from_arrays(t, signals["x"], signals["i"],
                              np.zeros_like(t), signals["xdot"], name)
    scenario = clean.scenario(solver or Solver(), name=name)
    response = simulate(clean.diagram(model, params), scenario)
    force = response.outputs["F"]
    if noise_N:
        force = force + np.random.default_rng(seed).normal(0.0, noise_N,
                                                           len(force))
    return Trace(clean.t, clean.x, clean.xdot, clean.i, force, name)


# ---------------------------------------------------------------------------
# Parameterisation
# ---------------------------------------------------------------------------

def hysteresis_from_rate(log10_rate, log10_ratio, n):
    """A, beta, gamma of the representative with z_max = 1 (Eq 2.2):
    A = beta + gamma = A_c, beta / gamma = 10^log10_ratio - 1."""
    rate = 10.0 ** log10_rate
    ratio = 10.0 ** log10_ratio - 1.0
    return {"A": rate, "beta": rate * ratio / (1.0 + ratio),
            "gamma": rate / (1.0 + ratio), "n": n}


def invariants(params):
    """The scale-free combinations of :data:`INVARIANTS` of a parameter set
    (either model).

    Parameters
    ----------
    params : mapping
        With ``alpha_a``, ``alpha_b``, ``A``, ``beta``, ``gamma``, ``n``.

    Returns
    -------
    dict
    """
    p = params
    z_max = hysteresis_bound(p)
    return {
        "alpha_a*z_max": p["alpha_a"] * z_max,
        "alpha_b*z_max": p["alpha_b"] * z_max,
        "alpha_a*A": p["alpha_a"] * p["A"],
        "alpha_b*A": p["alpha_b"] * p["A"],
        "beta/gamma": p["beta"] / p["gamma"],
        "A^(n-1)*(beta+gamma)": p["A"] ** (p["n"] - 1) * (p["beta"]
                                                          + p["gamma"]),
    }


def rescale(params, A):
    """The same force with z rescaled so that A takes the value ``A``:
    z -> s z, s = A / params["A"], alpha -> alpha / s, beta and gamma ->
    s^(1-n) times theirs (the invariance of the module docstring)."""
    s = A / params["A"]
    out = dict(params)
    out["A"] = float(A)
    for name in ("alpha_a", "alpha_b"):
        out[name] = params[name] / s
    for name in ("beta", "gamma"):
        out[name] = params[name] * s ** (1.0 - params["n"])
    return out


@dataclass(frozen=True, eq=False)
class Problem:
    """One identification problem: a trace, a model and what is fitted.

    Picklable (arrays and numbers only), so worker processes of
    :func:`mrdamper.sweep.sweep` evaluate it.

    Attributes
    ----------
    model : str
    trace : Trace
    fit_n : bool
        Fit the exponent n (else held at ``fixed["n"]``).
    fixed : dict
        Parameters held at a value: ``n`` (unless fitted), ``x0``, and those
        the trace cannot carry (the current slopes at a constant current,
        eta at zero current).
    solver : mrdamper.simulation.Solver
    """
    model: str
    trace: Trace
    fit_n: bool = False
    fixed: dict = field(default_factory=dict)
    solver: Solver = FIT_SOLVER

    # -- the parameter vectors ---------------------------------------------
    @property
    def nonlinear(self):
        """Names of the searched (nonlinear) parameters."""
        names = ["log10_A_c", "log10_1+beta/gamma"]
        if "eta" not in self.fixed:
            names.append("log10_eta")
        if self.fit_n:
            names.append("n")
        if self.model == "mbw":
            names += [f"log10_{r}/c1a" for r in MBW_RATIOS
                      if r not in self.fixed]
        return names

    @property
    def linear(self):
        """Names of the parameters solved by linear least squares."""
        if self.model == "bw":
            return [p for p in ("alpha_a", "alpha_b", "c0a", "c0b", "k0a",
                                "k0b") if p not in self.fixed]
        return ["c1a", "k1"]

    def bounds(self):
        """(low, high) arrays of the nonlinear parameters."""
        low, high = zip(*(BOX[name][:2] for name in self.nonlinear))
        return np.array(low), np.array(high)

    def params(self, q, c):
        """The full parameter set (z_max = 1 representative) of nonlinear
        ``q`` and linear ``c``."""
        named = dict(zip(self.nonlinear, q))
        p = {"x0": 0.0, **self.fixed}
        n = named.get("n", p.get("n"))
        p.update(hysteresis_from_rate(named["log10_A_c"],
                                      named["log10_1+beta/gamma"], n))
        if "log10_eta" in named:
            p["eta"] = 10.0 ** named["log10_eta"]
        linear = dict(zip(self.linear, c))
        if self.model == "bw":
            p.update(linear)
        else:
            scale = linear["c1a"]
            p["c1a"], p["k1"] = scale, linear["k1"]
            for r in MBW_RATIOS:
                if r not in self.fixed:
                    p[r] = scale * 10.0 ** named[f"log10_{r}/c1a"]
        return p

    def vector(self, params):
        """The inverse of :meth:`params`: (q, c) of a parameter set (any z
        scale; it is brought to z_max = 1)."""
        p = rescale(params, params["A"] / hysteresis_bound(params))
        rate = (p["A"] ** (p["n"] - 1) * (p["beta"] + p["gamma"])) \
            ** (1.0 / p["n"])
        named = {"log10_A_c": math.log10(rate),
                 "log10_1+beta/gamma": math.log10(1.0 + p["beta"] / p["gamma"]),
                 "log10_eta": math.log10(p["eta"]), "n": p["n"]}
        if self.model == "mbw":
            for r in MBW_RATIOS:
                named[f"log10_{r}/c1a"] = math.log10(max(p[r] / p["c1a"],
                                                         1e-300))
        q = np.array([named[name] for name in self.nonlinear])
        c = np.array([p[name] for name in self.linear])
        return q, c

    # -- the model through its diagram ---------------------------------------
    def simulation_params(self, q):
        """Parameters to simulate nonlinear ``q`` with: the states do not
        depend on the linear parameters, so these are placeholders (0 for
        the Bouc-Wen coefficients, c1a = 1 and k1 = 0 for the modified)."""
        if self.model == "bw":
            return self.params(q, np.zeros(len(self.linear)))
        return self.params(q, np.array([1.0, 0.0]))

    def regressors(self, q):
        """Simulate the trace with nonlinear ``q``; return the regressor
        matrix Phi (one column per linear parameter) and the offset F0, so
        that the force is F0 + Phi c for linear parameters c.

        Each column is the diagram's own force output at the simulated
        states with the linear parameters set to a unit vector (Bouc-Wen:
        F(e_j) - F(0); modified: F(c1a = 1, k1 = 0), which the common scale
        multiplies, and F(k1 = 1) - F(k1 = 0)).
        """
        diagram = _recorded_diagram(self.model, self.trace)
        scenario = replace(self.trace.scenario(self.solver),
                           params=self.simulation_params(q))
        response = simulate(diagram, scenario)
        compiled = compile_system(diagram)
        row = compiled.output_labels.index("F")
        full = scenario.system_params()

        def force(values):
            bound = compiled.bind({**full, **values})
            return bound.outputs(response.time, response.states)[row]

        if self.model == "bw":
            zero = {name: 0.0 for name in self.linear}
            offset = force(zero)
            columns = [force({**zero, name: 1.0}) - offset
                       for name in self.linear]
        else:
            offset = np.zeros(len(response.time))
            scaled = force({"k1": 0.0})
            columns = [scaled, force({"k1": 1.0}) - scaled]
        return np.column_stack(columns), offset

    def project(self, q):
        """Linear parameters of nonlinear ``q`` by bounded linear least
        squares (every one >= 0; c1a > 0).

        Returns
        -------
        c : ndarray
        residual : ndarray
            Measured minus fitted force (N), one per sample.
        phi, offset : ndarray
            As :meth:`regressors`.
        """
        phi, offset = self.regressors(q)
        target = self.trace.F - offset
        norms = np.linalg.norm(phi, axis=0)
        norms[norms == 0] = 1.0
        low = np.zeros(phi.shape[1])
        if self.model == "mbw":
            low[0] = 1e-12 * norms[0]     # c1a > 0, scaled column
        solution = optimize.lsq_linear(phi / norms, target,
                                       bounds=(low, np.inf), method="bvls")
        c = solution.x / norms
        return c, target - phi @ c, phi, offset


_DIAGRAMS = {}


def _recorded_diagram(model, trace):
    """The damper driven by ``trace``, built once per process and trace
    content (building the playback's spline costs more than a tenth of a
    run); parameters are passed at simulation time."""
    digest = hashlib.blake2b(digest_size=16)
    for values in (trace.t, trace.x, trace.xdot, trace.i):
        digest.update(np.ascontiguousarray(values).tobytes())
    key = (model, digest.hexdigest())
    if key not in _DIAGRAMS:
        if len(_DIAGRAMS) >= 8:
            _DIAGRAMS.pop(next(iter(_DIAGRAMS)))
        _DIAGRAMS[key] = trace.diagram(model)
    return _DIAGRAMS[key]


# ---------------------------------------------------------------------------
# Worker functions (module level, so that sweeps can pickle them)
# ---------------------------------------------------------------------------

def _cost(item):
    """(rms, c) of one nonlinear point; inf when the simulation fails."""
    problem, q = item
    try:
        c, residual, _, _ = problem.project(np.asarray(q))
    except (SimulationError, FloatingPointError, ValueError):
        return math.inf, None
    return float(np.sqrt(np.mean(residual ** 2))), c


def _residual(item):
    """The projected residual of one nonlinear point (None on failure)."""
    problem, q = item
    try:
        return problem.project(np.asarray(q))[1]
    except (SimulationError, FloatingPointError, ValueError):
        return None


def _regressors(item):
    """Phi and F0 of one nonlinear point."""
    problem, q = item
    return problem.regressors(np.asarray(q))


# ---------------------------------------------------------------------------
# The search
# ---------------------------------------------------------------------------

class _OutOfTime(Exception):
    """The time budget is spent."""


@dataclass
class Fit:
    """The result of :func:`identify`.

    Attributes
    ----------
    model : str
    params : dict
        Every parameter of the model's Table 3.1 column (and x0), with A
        held at ``scale_A`` (see :attr:`scale`): simulate these directly.
    std : dict
        Standard error of each of :attr:`params` (0 for the held ones;
        inf where the data determine nothing).
    invariants, invariants_std : dict
        The scale-free combinations (:data:`INVARIANTS`) and their
        standard errors; for a trace at one constant current I, also the
        coefficients at I (:func:`at_current`).
    fitted, held : list of str
        Parameters fitted from the data, and held at a value.
    scale : str
        How the scale of z was fixed.
    rms_error_N, rms_force_N : float
        RMS of measured minus fitted force, and of the measured force.
    warnings : list of str
    evaluations : int
        Simulations run.
    elapsed_s : float
    converged : bool
        Whether the local stage met its tolerance within the budget.
    """
    model: str
    params: dict
    std: dict
    invariants: dict
    invariants_std: dict
    fitted: list
    held: list
    scale: str
    rms_error_N: float
    rms_force_N: float
    warnings: list
    evaluations: int
    elapsed_s: float
    converged: bool
    samples: int = 0

    def as_json(self):
        """``{"model": ..., "params": {...}, "fit": {...}}``: the form
        :func:`read_params` reads back, with the fit's details."""
        return {"model": self.model,
                "params": {k: float(v) for k, v in self.params.items()},
                "fit": {
                    "std": _json_numbers(self.std),
                    "invariants": _json_numbers(self.invariants),
                    "invariants_std": _json_numbers(self.invariants_std),
                    "fitted": list(self.fitted), "held": list(self.held),
                    "scale": self.scale,
                    "rms_error_N": self.rms_error_N,
                    "rms_force_N": self.rms_force_N,
                    "samples": self.samples,
                    "warnings": list(self.warnings),
                    "evaluations": self.evaluations,
                    "elapsed_s": round(self.elapsed_s, 3),
                    "converged": self.converged}}

    def summary(self):
        """Printable lines: parameters with standard errors, invariants,
        the fit's RMS error and the warnings."""
        lines = [f"{self.model}: fitted to {self.samples} samples, "
                 f"{self.evaluations} simulations, {self.elapsed_s:.1f} s"
                 f"{'' if self.converged else ' (not converged)'}",
                 f"scale: {self.scale}", "parameters (value ± standard "
                 "error):"]
        for name in FITTED[self.model]:
            value, std = self.params[name], self.std.get(name, 0.0)
            note = "" if name in self.fitted else "  (held)"
            lines.append(f"  {name:8s} = {value:<14.6g} ± {_fmt_std(std):<10s}"
                         f" {UNITS[name]}{note}")
        lines.append("invariant combinations (what the force determines):")
        for name, value in self.invariants.items():
            lines.append(f"  {name:21s} = {value:<14.6g} ± "
                         f"{_fmt_std(self.invariants_std[name]):<10s} "
                         f"{INVARIANTS.get(name, '')}")
        lines.append(f"RMS error of the fit: {self.rms_error_N:.4g} N "
                     f"({100 * self.rms_error_N / self.rms_force_N:.3g} % of "
                     f"the force's RMS {self.rms_force_N:.4g} N)")
        lines += [f"warning: {w}" for w in self.warnings] or ["warnings: none"]
        return lines


def _fmt_std(value):
    return "inf" if not math.isfinite(value) else f"{value:.3g}"


def _json_numbers(mapping):
    """JSON has no infinity: undetermined standard errors become null."""
    return {k: (float(v) if math.isfinite(v) else None)
            for k, v in mapping.items()}


class _Search:
    """Evaluations of one problem under a time budget, keeping the best."""

    def __init__(self, problem, budget_s, progress, workers, executor,
                 started):
        self.problem, self.budget_s = problem, budget_s
        self.progress = progress or (lambda line: None)
        self.workers, self.executor = workers, executor
        self.started = started
        self.evaluations = 0
        self.best = (math.inf, None)          # (rms, q)

    def elapsed(self):
        return time.perf_counter() - self.started

    def check(self):
        if self.elapsed() > self.budget_s:
            raise _OutOfTime

    def map(self, function, points):
        self.evaluations += len(points)
        return sweep(function, [(self.problem, tuple(q)) for q in points],
                     executor=self.executor, workers=self.workers)

    def say(self, line):
        self.progress(f"identify {self.problem.model}: {line} "
                      f"[{self.elapsed():.1f} s of {self.budget_s:g} s]")

    def note(self, rms, q):
        if rms < self.best[0]:
            self.best = (rms, np.array(q, dtype=float))

    # -- global stage --------------------------------------------------------
    def global_stage(self, points, share):
        """Evaluate ``points`` in batches (two per worker) until done or
        ``share`` of the budget is spent (at least one batch runs); returns
        [(rms, q)] sorted by cost."""
        results = []
        batch = max(1, self.workers) * 2
        for start in range(0, len(points), batch):
            if results and self.elapsed() > share * self.budget_s:
                self.say(f"global stage stopped by the budget after "
                         f"{len(results)} of {len(points)} starts")
                break
            chunk = points[start:start + batch]
            for q, (rms, _) in zip(chunk, self.map(_cost, chunk)):
                results.append((rms, np.asarray(q)))
                self.note(rms, q)
            self.say(f"global stage {len(results)}/{len(points)} starts, "
                     f"best RMS {self.best[0]:.4g} N")
        return sorted(results, key=lambda r: r[0])

    # -- local stage ---------------------------------------------------------
    def residual(self, q):
        self.check()
        r = self.map(_residual, [q])[0]
        if r is None:
            return np.full(len(self.problem.trace.t), 1e6)
        self.note(float(np.sqrt(np.mean(r ** 2))), q)
        return r

    def jacobian(self, q, r0=None):
        """Forward differences of the projected residual, in parallel."""
        self.check()
        low, high = self.problem.bounds()
        steps = np.where(q + FD_STEP <= high, FD_STEP, -FD_STEP)
        points = [q + h * e for h, e in zip(steps, np.eye(len(q)))]
        if r0 is None:
            points.append(q)
        values = self.map(_residual, points)
        base = values.pop() if r0 is None else r0
        if base is None or any(v is None for v in values):
            return np.zeros((len(self.problem.trace.t), len(q)))
        return np.column_stack([(v - base) / h for v, h in zip(values, steps)])

    def local_stage(self, q0, label):
        """``least_squares`` from ``q0``; returns (q, converged)."""
        low, high = self.problem.bounds()
        q0 = np.clip(q0, low, high)
        cache = {}

        def fun(q):
            r = self.residual(q)
            cache["q"], cache["r"] = np.array(q), r
            rms = float(np.sqrt(np.mean(r ** 2)))
            self.say(f"{label}, evaluation {self.evaluations}, RMS "
                     f"{rms:.6g} N")
            return r

        def jac(q):
            r0 = cache["r"] if np.array_equal(cache.get("q"), q) else None
            return self.jacobian(q, r0)

        try:
            result = optimize.least_squares(
                fun, q0, jac=jac, bounds=(low, high), method="trf",
                x_scale=1.0, ftol=1e-6, xtol=1e-5, gtol=1e-8,
                max_nfev=200)
            return result.x, bool(result.status > 0)
        except _OutOfTime:
            self.say(f"{label} stopped by the budget")
            return self.best[1], False


def sobol_points(problem, count, seed):
    """``count`` scrambled Sobol points of the problem's nonlinear box
    (seeded), in the order drawn."""
    low, high = problem.bounds()
    sampler = qmc.Sobol(d=len(low), scramble=True, seed=seed)
    unit = sampler.random(count)
    return list(qmc.scale(unit, low, high))


def _held(trace, model, fit_n):
    """Parameters the trace cannot carry, held at a value, and why."""
    table = TABLE_3_1[model]
    fixed, reasons = {"x0": 0.0}, []
    if not fit_n:
        fixed["n"] = 2.0
    current = trace.constant_current()
    pairs = SCHEDULED[model]
    if current == 0.0:
        for _, slope in pairs:
            fixed[slope] = 0.0
        fixed["eta"] = float(table["eta"])
        reasons.append(
            f"the current is 0 throughout, so the slopes "
            f"{', '.join(b for _, b in pairs)} and the filter rate eta have "
            f"no effect on the force: the slopes are held at 0 and eta at "
            f"Table 3.1's {table['eta']:g} 1/s")
    elif current is not None:
        reasons.append(
            f"the current is {current:g} A throughout, so the data determine "
            f"the coefficients at {current:g} A ("
            + ", ".join(f"{a} + {b} * {current:g}" for a, b in pairs)
            + ", see the invariants) but barely how each splits into offset "
              "and slope: only the start-up transient of the current filter "
              "separates them")
    return fixed, reasons


def at_current(params, model, current):
    """The coefficients of Eq 2.3 / Eq 2.8 at one current (alpha times
    z_max, so that the combination is scale-free)."""
    z_max = hysteresis_bound(params)
    out = {}
    for a, b in SCHEDULED[model]:
        value = params[a] + params[b] * current
        key = f"{a}+{b}*{current:g}"
        if a == "alpha_a":
            value, key = value * z_max, f"({key})*z_max"
        out[key] = value
    return out


def identify(trace, model, fit_n=False, budget_s=300.0, seed=0,
             progress=None, workers=None, executor=None, scale_A=None,
             global_points=None, starts=None, solver=FIT_SOLVER):
    """Fit ``model``'s parameters to ``trace`` from a cold start.

    Parameters
    ----------
    trace : Trace
    model : str
        ``"bw"`` or ``"mbw"``.
    fit_n : bool
        Fit the exponent n too (else n = 2).
    budget_s : float
        Wall-clock budget (s). The global stage stops at 40 % of it (for
        the modified model: the Bouc-Wen stage at 60 %, the seeds around it
        at 70 %), the local stage when it is spent; the final confidence
        step (one Jacobian) always runs.
    seed : int
        Seed of the global stage's Sobol sample.
    progress : callable, optional
        Called with one line of text per step.
    workers, executor
        Where the parallel evaluations run (:func:`mrdamper.sweep.sweep`).
    scale_A : float, optional
        The value A is held at in :attr:`Fit.params`; defaults to Table
        3.1's A of the model.
    global_points : int, optional
        Points of the global stage (default 32 for the Bouc-Wen model, 64
        with n; 16 seeds for the modified model's second stage).
    starts : int, optional
        Local fits from the best distinct points of the global stage
        (default 2 for the Bouc-Wen model, 1 for the modified model, whose
        local fit costs ten times more).
    solver : mrdamper.simulation.Solver

    Returns
    -------
    Fit
    """
    if model not in FITTED:
        raise ValueError(f"model must be one of {sorted(FITTED)}, got "
                         f"{model!r}")
    started = time.perf_counter()
    workers = workers or default_workers()
    fixed, reasons = _held(trace, model, fit_n)
    problem = Problem(model, trace, fit_n, fixed, solver)
    search = _Search(problem, budget_s, progress, workers, executor, started)
    search.say(f"{len(trace.t)} samples over {trace.duration:g} s, "
               f"{len(problem.nonlinear)} searched and "
               f"{len(problem.linear)} linear parameters")
    if model == "bw":
        count = global_points or (64 if fit_n else 32)
        ranked = search.global_stage(sobol_points(problem, count, seed), 0.4)
    else:
        ranked = _modified_seeds(search, problem, fit_n, seed, global_points)
    converged = False
    starts = starts or (2 if model == "bw" else 1)
    for k, (_, q0) in enumerate(_distinct(ranked, problem, starts)):
        if search.elapsed() > search.budget_s:
            break
        _, ok = search.local_stage(q0, f"local fit {k + 1}")
        converged = converged or ok
    best_q = search.best[1]
    if best_q is None:
        raise SimulationError(f"identify {model}: no simulation of the trace "
                              f"succeeded")
    return _finish(search, problem, best_q, converged, reasons,
                   scale_A if scale_A is not None else TABLE_3_1[model]["A"],
                   trace.constant_current())


def _distinct(ranked, problem, count):
    """The best ``count`` finite points of ``ranked``, at least 5 % of the
    box apart from each other."""
    low, high = problem.bounds()
    chosen = []
    for rms, q in ranked:
        if not math.isfinite(rms):
            continue
        if all(np.max(np.abs(q - p) / (high - low)) > 0.05 for _, p in chosen):
            chosen.append((rms, q))
        if len(chosen) == count:
            break
    return chosen


def _modified_seeds(search, problem, fit_n, seed, count):
    """Global stage of the modified model: fit the Bouc-Wen model to the
    trace (its own global and local stages), then seed the modified model
    around it (c1 from 2 to 1000 times c0, c1b/c1a and k0/c1a over their
    boxes, Sobol), returning the seeds ranked by their cost."""
    held = {k: v for k, v in problem.fixed.items() if k in ("x0", "n", "eta")}
    if problem.fixed.get("alpha_b") == 0.0:          # zero current
        held.update({b: 0.0 for _, b in SCHEDULED["bw"]})
    bw = Problem("bw", problem.trace, fit_n, held, problem.solver)
    stage = _Search(bw, 0.6 * search.budget_s, search.progress,
                    search.workers, search.executor, search.started)
    stage.say("Bouc-Wen stage: seeds for the modified model")
    ranked = stage.global_stage(sobol_points(bw, 64 if fit_n else 32, seed),
                                0.25)
    _, start = ranked[0]
    q_bw, _ = stage.local_stage(start, "Bouc-Wen stage local fit")
    search.evaluations += stage.evaluations
    _, c_bw = _cost((bw, tuple(q_bw)))
    search.evaluations += 1
    p_bw = bw.params(q_bw, c_bw)

    count = count or 16
    sampler = qmc.Sobol(d=3, scramble=True, seed=seed + 1)
    unit = sampler.random(count)
    seeds = []
    for u1, u2, u3 in unit:
        c0a = max(p_bw["c0a"], 1e-3)
        c1a = c0a * 10.0 ** (math.log10(2.0) + u1 * (3.0 - math.log10(2.0)))
        factor = (c1a + c0a * c1a / (c1a - c0a)) / c1a
        p = {"alpha_a": p_bw["alpha_a"] * factor,
             "alpha_b": p_bw["alpha_b"] * factor,
             "c0a": p_bw["c0a"] * factor, "c0b": p_bw["c0b"] * factor,
             "c1a": c1a, "c1b": c1a * 10.0 ** (-3.0 + 3.5 * u2),
             "k0": c1a * 10.0 ** (-6.0 + 7.0 * u3), "k1": p_bw["k0a"],
             "A": p_bw["A"], "beta": p_bw["beta"], "gamma": p_bw["gamma"],
             "n": p_bw["n"], "eta": p_bw.get("eta", problem.fixed.get("eta"))}
        for name, value in problem.fixed.items():
            p[name] = value
        floor = {r: 10.0 ** BOX[f"log10_{r}/c1a"][0] * c1a
                 for r in MBW_RATIOS}
        p = {k: (max(v, floor[k]) if k in floor and k not in problem.fixed
                 else v) for k, v in p.items()}
        q, _ = problem.vector(p)
        low, high = problem.bounds()
        seeds.append(np.clip(q, low, high))
    search.say(f"modified model: {len(seeds)} seeds around the Bouc-Wen fit")
    return search.global_stage(seeds, 0.7)


def _finish(search, problem, q, converged, reasons, scale_A,
            current=None):
    """Linear parameters, confidence and warnings at the optimum."""
    c, residual, phi, offset = problem.project(q)
    search.evaluations += 1
    search.say("confidence: Jacobian at the optimum")
    low, high = problem.bounds()
    steps = np.where(q + FD_STEP <= high, FD_STEP, -FD_STEP)
    points = [q + h * e for h, e in zip(steps, np.eye(len(q)))]
    search.evaluations += len(points)
    perturbed = sweep(_regressors, [(problem, tuple(p)) for p in points],
                      executor=search.executor, workers=search.workers)
    model_force = offset + phi @ c
    jac = [((o + f @ c) - model_force) / h
           for (f, o), h in zip(perturbed, steps)]
    jac = np.column_stack(jac + [phi[:, j] for j in range(len(c))])
    phi_all = np.concatenate([q, c])
    dof = max(len(residual) - len(phi_all), 1)
    sigma2 = float(residual @ residual) / dof
    cov, blind = _pinv_normal(jac)
    cov *= sigma2

    order = list(TABLE_3_1[problem.model])

    def reported(vector):
        p = problem.params(vector[:len(q)], vector[len(q):])
        scaled = rescale(p, scale_A)
        combinations = invariants(p)
        if current:
            combinations.update(at_current(p, problem.model, current))
        return {k: scaled[k] for k in order}, combinations

    params, inv = reported(phi_all)
    names, inv_names = list(params), list(inv)

    def flat(p, i):
        return np.array([p[k] for k in names] + [i[k] for k in inv_names])

    values = flat(params, inv)
    transform = np.empty((len(values), len(phi_all)))
    for j in range(len(phi_all)):
        h = 1e-7 * max(abs(phi_all[j]), 1.0)
        shifted = phi_all.copy()
        shifted[j] += h
        transform[:, j] = (flat(*reported(shifted)) - values) / h
    var = np.einsum("ij,jk,ik->i", transform, cov, transform)
    unseen = (np.abs(transform[:, blind]) > 0).any(axis=1)
    std = np.where(unseen, np.inf, np.sqrt(np.maximum(var, 0.0)))
    std_params = dict(zip(names, std[:len(names)]))
    std_inv = dict(zip(inv_names, std[len(names):]))

    held = sorted(k for k in problem.fixed if k in FITTED[problem.model])
    fitted = [k for k in FITTED[problem.model] if k not in held and k != "A"]
    for k in held + ["A", "x0"]:
        std_params[k] = 0.0
    warnings = list(reasons)
    for name in fitted:
        value, s = params[name], std_params[name]
        if not s <= UNDETERMINED_RELATIVE_STD * abs(value):
            warnings.append(
                f"{name} = {value:.4g} {UNITS[name]} is not determined by "
                f"the data (standard error {_fmt_std(s)}, more than "
                f"{100 * UNDETERMINED_RELATIVE_STD:g} % of the value)")
    if not converged:
        warnings.append("the local fit did not converge within the budget; "
                        "the parameters are the best found so far")
    rms = float(np.sqrt(np.mean(residual ** 2)))
    table_A = TABLE_3_1[problem.model]["A"]
    scale = (f"A is held at {scale_A:g}"
             + (" (Table 3.1's value)" if scale_A == table_A else "")
             + ": the force is unchanged under z -> s z, alpha -> alpha/s, "
               "A -> A s, beta and gamma -> s^(1-n) times theirs, so only "
               "alpha*z_max, alpha*A, beta/gamma and A^(n-1)*(beta+gamma) "
               "are determined (see invariants)")
    elapsed = search.elapsed()
    search.say(f"done: RMS error {rms:.6g} N, {search.evaluations} "
               f"simulations")
    return Fit(problem.model, {k: float(v) for k, v in params.items()},
               {k: float(v) for k, v in std_params.items()},
               {k: float(v) for k, v in inv.items()},
               {k: float(v) for k, v in std_inv.items()},
               fitted, held, scale, rms,
               float(np.sqrt(np.mean(problem.trace.F ** 2))), warnings,
               search.evaluations, elapsed, converged, len(problem.trace.t))


def _pinv_normal(jac):
    """(J^T J)^+ with the columns scaled to unit norm, and the parameters
    the data do not see: those with a component along a direction whose
    relative singular value is below 1e-10 (or a zero column). Their rows
    and columns of the returned matrix are 0.

    Returns
    -------
    cov : ndarray
    blind : ndarray of bool
    """
    norms = np.linalg.norm(jac, axis=0)
    safe = np.where(norms == 0, 1.0, norms)
    _, s, vt = np.linalg.svd(jac / safe, full_matrices=False)
    keep = s > 1e-10 * s[0]
    cov = (vt[keep].T / s[keep] ** 2) @ vt[keep] / np.outer(safe, safe)
    blind = (norms == 0) | (np.abs(vt[~keep]) > 1e-6).any(axis=0)
    cov[blind, :] = 0.0
    cov[:, blind] = 0.0
    return cov, blind


# ---------------------------------------------------------------------------
# Parameter files
# ---------------------------------------------------------------------------

def read_params(path, model=None):
    """Read a parameter file ``{"model": "bw", "params": {...}}`` (as
    ``mrdamper identify --out`` writes it; other keys are ignored).

    Parameters
    ----------
    path : str or path
    model : str, optional
        The model the caller expects; the file must name the same one.

    Returns
    -------
    model : str
    params : dict
        The file's parameters (a subset of the model's Table 3.1 column;
        the rest keep Table 3.1's values), checked with
        :func:`mrdamper.validation.validate_params` together with those.

    Raises
    ------
    ParamsFileError
        One line naming the file and the key at fault.
    """
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as err:
        raise ParamsFileError(f"{path}: cannot be read: "
                              f"{err.strerror or err}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        where = (f" at line {err.lineno} column {err.colno}"
                 if isinstance(err, json.JSONDecodeError) else "")
        raise ParamsFileError(f"{path}: not valid JSON{where}") from None
    if not isinstance(data, dict):
        raise ParamsFileError(f"{path}: expected an object with the keys "
                              f"'model' and 'params'")
    found = data.get("model")
    if found not in MODELS:
        raise ParamsFileError(f"{path}: key 'model': {found!r} is not one of "
                              f"{', '.join(sorted(MODELS))}")
    if model is not None and found != model:
        raise ParamsFileError(f"{path}: key 'model': the file is for {found!r},"
                              f" not {model!r}")
    params = data.get("params")
    if not isinstance(params, dict):
        raise ParamsFileError(f"{path}: key 'params': expected an object of "
                              f"parameter values")
    table = TABLE_3_1[found]
    for name, value in params.items():
        if name not in table:
            raise ParamsFileError(
                f"{path}: key 'params.{name}': not a parameter of the "
                f"{found} model (expected some of {', '.join(table)})")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamsFileError(f"{path}: key 'params.{name}': {value!r} "
                                  f"is not a number")
    try:
        validate_params({**table, **params})
    except ParameterError as err:
        key = (f"params.{err.name}" if err.name in table
               else "params (beta, gamma)")
        raise ParamsFileError(f"{path}: key '{key}': {err}") from None
    return found, {k: float(v) for k, v in params.items()}


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------

def cmd_identify(args):
    """``mrdamper identify``: fit, print, and write the JSON."""
    try:
        trace = read_trace(args.csv)
    except TraceError as err:
        print(f"mrdamper identify: error: {err}", file=sys.stderr)
        return 2
    fit = identify(trace, args.model, fit_n=args.fit_n,
                   budget_s=args.budget, seed=args.seed,
                   progress=lambda line: print(line, file=sys.stderr,
                                               flush=True))
    for line in fit.summary():
        print(line)
    if args.out:
        write_text(args.out, json.dumps(fit.as_json(), indent=2) + "\n")
        print(f"wrote {args.out}")
    return 0


def add_identify(sub):
    """Add ``mrdamper identify`` to the subcommands ``sub``."""
    from mrdamper.options import POSITIVE

    parser = sub.add_parser(
        "identify", help="fit a damper model's parameters to a measured "
                         "trace (Section 3.5)")
    parser.add_argument("--model", required=True, choices=sorted(FITTED),
                        help="bw: Bouc-Wen (Fig 3.11); mbw: modified "
                             "(Fig 3.19)")
    parser.add_argument("--csv", required=True,
                        help="trace: a header row with the columns t,x,i,F "
                             "(s, m, A, N; optionally xdot, m/s), uniformly "
                             "sampled")
    parser.add_argument("--out", help="write the fitted parameters to this "
                                      "JSON file (read back by simulate "
                                      "--params)")
    parser.add_argument("--fit-n", action="store_true",
                        help="fit the exponent n too (default: n = 2)")
    parser.add_argument("--budget", type=POSITIVE, default=300.0,
                        help="wall-clock budget, s (default 300)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the global stage (default 0)")
    parser.set_defaults(func=cmd_identify)


# ---------------------------------------------------------------------------
# The report's section
# ---------------------------------------------------------------------------

#: The excitation of the report's identification runs: a large slow stroke
#: reaching the thesis's 1 m/s (x = sin(t) m) and two small fast ones for
#: the pre-yield region and the reversals, with the current stepped through
#: 0-5 A in 0.5 A steps.
REPORT_EXCITATION = {"duration": 5.0, "rate": 1000, "seed": 11,
                     "amplitudes_m": (0.25, 0.02, 0.004),
                     "frequencies_hz": (0.6, 1.7, 3.3),
                     "levels_A": tuple(0.5 * k for k in range(11)),
                     "hold_s": 0.4}

#: White force noise added to the report's Table 3.1 Bouc-Wen trace (N RMS).
REPORT_NOISE_N = 1.0


def _rows(names, true, fit_values, fit_std, units, determined=None):
    rows = []
    for name in names:
        t, v, s = float(true[name]), float(fit_values[name]), fit_std[name]
        row = {"parameter": name, "unit": units.get(name, ""), "true": t,
               "recovered": v,
               "std": float(s) if math.isfinite(s) else None,
               "deviation_pct": (float(100 * (v - t) / t) if t else None)}
        if determined is not None:
            row["determined"] = determined(name)
        rows.append(row)
    return rows


def report_signals():
    """The sampled :data:`REPORT_EXCITATION`."""
    ex = REPORT_EXCITATION
    return rich_excitation(ex["duration"], ex["rate"], ex["seed"],
                           ex["amplitudes_m"], ex["frequencies_hz"],
                           ex["levels_A"], ex["hold_s"])


#: The report's two fits: the trace each is made from.
REPORT_FITS = {
    "table": ("bw", REPORT_NOISE_N),     # Table 3.1 bw column + noise
    "mbw": ("mbw", 0.0),                 # Table 3.1 mbw column, noise-free
}


def report_fit(which):
    """One of the report's fits (:data:`REPORT_FITS`), in one process: the
    Bouc-Wen model identified from the trace of that model's Table 3.1
    column (a module-level function, so the two run in parallel)."""
    model, noise = REPORT_FITS[which]
    trace = simulated_trace(model, report_signals(), noise_N=noise, seed=1,
                            source=f"Table 3.1 {model}")
    scale_A = TABLE_3_1["bw"]["A"]
    return identify(trace, "bw", budget_s=60.0, seed=0, starts=1,
                    global_points=16, workers=1, scale_A=scale_A)


def identification_results(stream=None, workers=None, executor=None):
    """Identification at work, for ``mrdamper reproduce``.

    1. Bouc-Wen data simulated from Table 3.1's column (through the
       project's diagram) under :data:`REPORT_EXCITATION`, plus
       :data:`REPORT_NOISE_N` of white noise, identified from a cold start:
       every parameter beside the true one (A held at the true value, so
       the representative is directly comparable), the invariant
       combinations, and which parameters the data determine.
    2. The Bouc-Wen model fitted to the modified model's output (Table 3.1's
       modified column, noise-free, same excitation): the RMS error says
       how close the two models are at their best (Section 4.1.1: "almost
       no huge differences"), beside the RMS difference of the two Table
       3.1 columns on the same excitation and on the thesis's x = sin(t) m
       at 0 A (Figs 4.1-4.3).

    The two fits run in parallel (:func:`mrdamper.sweep.sweep`), each in
    one process.

    Returns
    -------
    dict
        JSON-able.
    """
    def say(line):
        if stream is not None:
            print(f"identification: {line}", file=stream, flush=True)

    ex = REPORT_EXCITATION
    signals = report_signals()
    fit, best = sweep(report_fit, list(REPORT_FITS), executor=executor,
                      workers=workers)

    # 1. Table 3.1's Bouc-Wen column, recovered.
    table = TABLE_3_1["bw"]
    say(f"Bouc-Wen from Table 3.1 + {REPORT_NOISE_N:g} N noise: RMS error "
        f"{fit.rms_error_N:.3f} N, {fit.evaluations} runs in "
        f"{fit.elapsed_s:.1f} s")
    undetermined = {w.split(" = ")[0] for w in fit.warnings
                    if "not determined by the data" in w}
    recovery = {
        "scale": fit.scale,
        "parameters": _rows(FITTED["bw"], table, fit.params, fit.std, UNITS,
                            lambda name: (None if name not in fit.fitted
                                          else name not in undetermined)),
        "invariants": _rows(list(INVARIANTS), invariants(table),
                            fit.invariants, fit.invariants_std, INVARIANTS),
        "rms_error_N": fit.rms_error_N, "noise_N": REPORT_NOISE_N,
        "rms_force_N": fit.rms_force_N, "warnings": fit.warnings,
        "evaluations": fit.evaluations,
        "converged": fit.converged,
    }

    # 2. Bouc-Wen fitted to the modified model's output.
    say(f"Bouc-Wen fitted to the modified model: RMS error "
        f"{best.rms_error_N:.3f} N, {best.evaluations} runs in "
        f"{best.elapsed_s:.1f} s")
    modified = simulated_trace("mbw", signals)
    table_bw = simulated_trace("bw", signals)
    again = simulated_trace("bw", signals, best.params)
    error = again.F - modified.F
    thesis = Scenario("bw_vs_mbw/fitted", model="bw")
    sine = {name: simulate(MODELS[name](), replace(thesis, model=name)
                           ).outputs["F"] for name in ("bw", "mbw")}
    sine_fitted = simulate(MODELS["bw"](),
                           replace(thesis, params=best.params)).outputs["F"]
    closeness = {
        "rms_error_N": _round(np.sqrt(np.mean(error ** 2))),
        "max_error_N": _round(np.max(np.abs(error))),
        "rms_mbw_force_N": _round(best.rms_force_N),
        "relative_rms_error": _round(np.sqrt(np.mean(error ** 2))
                                     / best.rms_force_N),
        "table_columns_rms_difference_N": _round(np.sqrt(np.mean(
            (table_bw.F - modified.F) ** 2))),
        "sine_0A_table_columns_rms_difference_N": _round(np.sqrt(np.mean(
            (sine["bw"] - sine["mbw"]) ** 2))),
        "sine_0A_fitted_rms_difference_N": _round(np.sqrt(np.mean(
            (sine_fitted - sine["mbw"]) ** 2))),
        "parameters": [{"parameter": p, "unit": UNITS[p],
                        "fitted": best.params[p], "table_bw": table[p]}
                       for p in FITTED["bw"]],
        "invariants": [{"name": k, "unit": INVARIANTS[k],
                        "fitted": best.invariants[k],
                        "table_bw": invariants(table)[k],
                        "table_mbw": invariants(TABLE_3_1["mbw"])[k]}
                       for k in INVARIANTS],
        "warnings": best.warnings,
        "evaluations": best.evaluations,
    }
    return {
        "method": ("variable projection: the linear coefficients by bounded "
                   "linear least squares inside a seeded Sobol global stage "
                   "and scipy.optimize.least_squares over the hysteresis "
                   "rate, beta/gamma and eta; the force simulated through "
                   "the damper diagram driven by the recorded x, xdot, i "
                   "(diagrams.recorded); confidence from the Jacobian"),
        "excitation": {"duration_s": ex["duration"], "rate_hz": ex["rate"],
                       "amplitudes_m": list(ex["amplitudes_m"]),
                       "frequencies_hz": list(ex["frequencies_hz"]),
                       "current_levels_A": list(ex["levels_A"]),
                       "hold_s": ex["hold_s"],
                       "peak_velocity_m_per_s": _round(np.max(np.abs(
                           signals["xdot"])))},
        "bw_from_table_3_1": recovery,
        "bw_fitted_to_mbw": closeness,
    }


def _round(value, digits=6):
    return float(round(float(value), digits))
