"""The parameterisation of an identification and the variable projection
through the damper diagram (see :mod:`mrdamper.studies.identification`)."""

import hashlib
import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import optimize

from mrdamper.blocks.dynamics import hysteresis_bound
from mrdamper.engine.fastpath import flatten
from mrdamper.studies.identification.trace import FIT_SOLVER, Trace
from mrdamper.engine.simulation import (SimulationError, Solver, bind,
                                       prepare, simulate)
from mrdamper.constants.thesis import CURRENT_MAX_A, CURRENT_MIN_A
from mrdamper.constants.zoo import DEFAULTS
from mrdamper.models import registry

#: Parameters of each model the fit determines, in Table 3.1's order.
FITTED = {
    "bw": ("alpha_a", "alpha_b", "c0a", "c0b", "k0a", "k0b", "x0", "gamma",
           "beta", "A", "n", "eta"),
    "mbw": ("alpha_a", "alpha_b", "c0a", "c0b", "c1a", "c1b", "k0", "k1",
            "x0", "gamma", "beta", "A", "n", "eta"),
}

@dataclass(frozen=True)
class Reviewed:
    """How a model beside the thesis's two (:mod:`mrdamper.models`) is
    fitted: its force is linear in ``linear`` once ``searched`` (names of
    :data:`BOX`; ``log10_NAME`` searches log10 of parameter NAME) and the
    command filter's eta are given. A linear parameter is >= 0 unless it
    is in ``free``."""
    searched: tuple
    linear: tuple
    free: tuple = ("f0",)


#: The models beside the thesis's two and how each is fitted, from their
#: descriptions.
REVIEWED = {key: Reviewed(tuple(model.searched), model.linear, model.free)
            for key, model in registry().items()}
FITTED.update({model: tuple(DEFAULTS[model]) for model in REVIEWED})

#: The force offset each model's x0 stands for, reported beside it with
#: its standard error: the force at x = 0 that the spring term leaves
#: (at zero command for the Bouc-Wen model, whose stiffness is k0a + k0b u);
#: and the combinations the other models' descriptions report.
OFFSETS = {"bw": ("f0 = -k0a*x0", lambda p: -p["k0a"] * p["x0"]),
           "mbw": ("f0 = -k1*x0", lambda p: -p["k1"] * p["x0"]),
           **{key: model.offset for key, model in registry().items()
              if model.offset}}

#: Standard error, relative to the value, above which a parameter is
#: reported as not determined by the data.
UNDETERMINED_RELATIVE_STD = 0.1

#: The scale-free combinations a force trace determines (see
#: :mod:`mrdamper.studies.identification`), with their units.
INVARIANTS = {
    "alpha_a*z_max": "N", "alpha_b*z_max": "N/A",
    "alpha_a*A": "N", "alpha_b*A": "N/A",
    "beta/gamma": "-", "A^(n-1)*(beta+gamma)": "1/m^n",
}

#: The coefficients of each model that depend on the current, as
#: (offset, slope) pairs of Eq 2.3 / Eq 2.8.
SCHEDULED = {"bw": (("alpha_a", "alpha_b"), ("c0a", "c0b"), ("k0a", "k0b")),
             "mbw": (("alpha_a", "alpha_b"), ("c0a", "c0b"), ("c1a", "c1b")),
             # the other models': each "..a" offset with its "..b" slope
             **{key: model.scheduled() for key, model in registry().items()}}

#: Search box of the nonlinear parameters (physical ranges): name ->
#: (low, high, description).
BOX = {
    "log10_A_c": (1.0, 5.0, "hysteresis rate A_c = (A^(n-1) (beta + gamma))"
                            "^(1/n) from 10 to 1e5 1/m"),
    "log10_1+beta/gamma": (-1.0, math.log10(21.0), "beta / gamma from -0.9 "
                                                   "to 20"),
    "log10_eta": (0.0, 4.0, "eta from 1 to 1e4 1/s"),
    "n": (1.0, 4.0, "n from 1 to 4"),
    # The Bouc-Wen model's spring rest position (Eq 2.1): the force offset
    # k0 (u) x0 depends on the command, so x0 is searched; every start
    # has it at 0
    # (:func:`mrdamper.studies.identification.search.sobol_points`).
    "x0": (-1.0, 1.0, "spring rest position x0 from -1 to 1 m"),
    # Modified model: coefficients relative to c1a (alpha at z_max = 1).
    "log10_alpha_a/c1a": (-6.0, 1.0, "alpha_a z_max / c1a, m/s"),
    "log10_alpha_b/c1a": (-8.0, 1.0, "alpha_b z_max / c1a, m/s/A"),
    "log10_c0a/c1a": (-6.0, 1.0, "c0a / c1a"),
    "log10_c0b/c1a": (-8.0, 1.0, "c0b / c1a, 1/A"),
    "log10_c1b/c1a": (-8.0, 1.0, "c1b / c1a, 1/A"),
    "log10_k0/c1a": (-12.0, 2.0, "k0 / c1a, 1/s"),
    # The other models' (their descriptions, searched and initial states).
    **{name: box for model in registry().values()
       for name, box in {**model.searched, **model.initial}.items()},
    # The state at the first sample of a trace not from rest.
    "u0": (CURRENT_MIN_A, CURRENT_MAX_A, "filtered current u, A"),
    "z0": (-1.0, 1.0, "z / z_max"),
    "y0-x0": (None, None, "internal displacement y minus x, m (box: the "
                          "trace's stroke either side)"),
}

#: The initial state of each model a trace not from rest is fitted with,
#: in the diagram's state order (u, z, y): searched names.
INITIAL = {"bw": ("u0", "z0"), "mbw": ("u0", "z0", "y0-x0"),
           **{key: ("u0", *model.initial)
              for key, model in registry().items()}}

#: Coefficients of the modified model searched relative to c1a.
MBW_RATIOS = ("alpha_a", "alpha_b", "c0a", "c0b", "c1b", "k0")

#: Finite-difference step of each nonlinear parameter (log10 units, or
#: absolute for n and x0, m): large against the solver's error (rtol 1e-8), small
#: against the curvature. Measured on the modified model fitted to a noisy
#: trace of Table 3.1's column: with 1e-3 the local fit stalls (xtol) at
#: an RMS error 6e-4 N above the true parameters' (c1a 3.8 standard errors
#: off); with 1e-4 it ends below theirs, every parameter within 2 standard
#: errors.
FD_STEP = 1e-4

#: The step on a measured record, run with :data:`MEASURED_SOLVER`'s looser
#: tolerances: the solver's error (about 0.3 N at rtol 1e-7 on ranran_50)
#: must stay small against the step's effect on the force.
MEASURED_FD_STEP = 1e-3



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
    :func:`mrdamper.studies.sweep.sweep` evaluate it.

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
    solver : mrdamper.engine.simulation.Solver
    initial : bool
        Search the state at the first sample too (:data:`INITIAL`: u, z in
        units of z_max, and the modified model's y - x), for a trace that
        does not start from rest; else every run starts at rest (all states
        0).
    backend : str, optional
        The runs' backend (:class:`mrdamper.engine.simulation.Scenario`).
    """
    model: str
    trace: Trace
    fit_n: bool = False
    fixed: dict = field(default_factory=dict)
    solver: Solver = FIT_SOLVER
    initial: bool = False
    backend: str | None = None
    fd_step: float = FD_STEP

    # -- the parameter vectors ---------------------------------------------
    @property
    def nonlinear(self):
        """Names of the searched (nonlinear) parameters."""
        names = (list(REVIEWED[self.model].searched)
                 if self.model in REVIEWED
                 else ["log10_A_c", "log10_1+beta/gamma"])
        if "eta" not in self.fixed:
            names.append("log10_eta")
        if self.fit_n:
            names.append("n")
        if self.model == "bw" and "x0" not in self.fixed:
            names.append("x0")
        if self.model == "mbw":
            names += [f"log10_{r}/c1a" for r in MBW_RATIOS
                      if r not in self.fixed]
        return names + self.initial_names

    @property
    def initial_names(self):
        """The searched names of the initial state (none from rest; no u0
        where the current has no effect on the force)."""
        if not self.initial:
            return []
        return [name for name in INITIAL[self.model]
                if not (name == "u0" and "eta" in self.fixed)]

    @property
    def linear(self):
        """Names of the parameters solved by linear least squares."""
        if self.model in REVIEWED:
            return [p for p in REVIEWED[self.model].linear
                    if p not in self.fixed]
        if self.model == "bw":
            return [p for p in ("alpha_a", "alpha_b", "c0a", "c0b", "k0a",
                                "k0b") if p not in self.fixed]
        # the modified model's offset: F = c1 ydot + k1 x + f0, f0 = -k1 x0
        return ["c1a", "k1"] + ([] if "x0" in self.fixed else ["f0"])

    def bounds(self):
        """(low, high) arrays of the nonlinear parameters."""
        stroke = (float(np.ptp(self.trace.x)) + abs(float(self.trace.x[0]))
                  + 1e-3)
        pairs = [(-stroke, stroke) if name == "y0-x0" else BOX[name][:2]
                 for name in self.nonlinear]
        low, high = np.array(pairs, dtype=float).reshape(-1, 2).T
        return low, high

    def initial_state(self, q):
        """The state at the first sample of nonlinear ``q`` (u, z in the
        z_max = 1 representative, y for the modified model), or None (at
        rest) when it is not searched."""
        if not self.initial:
            return None
        named = dict(zip(self.nonlinear, q))
        if self.model in REVIEWED:
            return np.array([named.get(name, 0.0)
                             for name in INITIAL[self.model]])
        state = [named.get("u0", 0.0), named["z0"]]
        if self.model == "mbw":
            state.append(float(self.trace.x[0]) + named["y0-x0"])
        return np.array(state, dtype=float)

    def at_rest(self):
        """The searched initial state's values at rest (all states 0)."""
        rest = {"y0-x0": -float(self.trace.x[0])}
        return np.array([rest.get(name, 0.0) for name in self.initial_names])

    def params(self, q, c):
        """The full parameter set (z_max = 1 representative) of nonlinear
        ``q`` and linear ``c``."""
        named = dict(zip(self.nonlinear, q))
        if self.model in REVIEWED:
            p = dict(self.fixed)
            for name, value in named.items():
                if name.startswith("log10_"):
                    p[name[len("log10_"):]] = 10.0 ** value
                elif name in DEFAULTS[self.model]:
                    p[name] = value
            p.update(zip(self.linear, c))
            return p
        p = {"x0": 0.0, **self.fixed}
        if "x0" in named:
            p["x0"] = named["x0"]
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
            if "f0" in linear:
                p["x0"] = (-linear["f0"] / linear["k1"] if linear["k1"] > 0
                           else 0.0)
            for r in MBW_RATIOS:
                if r not in self.fixed:
                    p[r] = scale * 10.0 ** named[f"log10_{r}/c1a"]
        return p

    def vector(self, params):
        """The inverse of :meth:`params`: (q, c) of a parameter set (any z
        scale; it is brought to z_max = 1), the initial state, if searched,
        at rest."""
        if self.model in REVIEWED:
            q = [math.log10(params[name[len("log10_"):]])
                 if name.startswith("log10_") else params[name]
                 for name in self.nonlinear if name not in self.initial_names]
            c = np.array([params[name] for name in self.linear])
            return np.concatenate([q, self.at_rest()]), c
        p = rescale(params, params["A"] / hysteresis_bound(params))
        rate = (p["A"] ** (p["n"] - 1) * (p["beta"] + p["gamma"])) \
            ** (1.0 / p["n"])
        named = {"log10_A_c": math.log10(rate),
                 "log10_1+beta/gamma": math.log10(1.0 + p["beta"] / p["gamma"]),
                 "log10_eta": math.log10(p["eta"]), "n": p["n"],
                 "x0": p.get("x0", 0.0)}
        if self.model == "mbw":
            for r in MBW_RATIOS:
                named[f"log10_{r}/c1a"] = math.log10(max(p[r] / p["c1a"],
                                                         1e-300))
        q = np.array([named[name] for name in self.nonlinear
                      if name not in self.initial_names])
        p["f0"] = -p["k1"] * p.get("x0", 0.0) if "k1" in p else 0.0
        c = np.array([p[name] for name in self.linear])
        return np.concatenate([q, self.at_rest()]), c

    # -- the model through its diagram ---------------------------------------
    def simulation_params(self, q):
        """Parameters to simulate nonlinear ``q`` with: the states do not
        depend on the linear parameters, so these are placeholders (0 for
        the Bouc-Wen coefficients, c1a = 1 and k1 = 0 for the modified)."""
        if self.model != "mbw":
            return self.params(q, np.zeros(len(self.linear)))
        return self.params(q, np.array([1.0, 0.0, 0.0][:len(self.linear)]))

    def prepare(self, q):
        """Generate and compile the compiled backend's code of this
        problem's runs (:func:`mrdamper.engine.simulation.prepare`), one
        diagram per record, with nonlinear ``q``'s parameters, without
        integrating: the code is the same for every ``q``."""
        for part in self.trace.parts():
            prepare(recorded_diagram(self.model, part),
                    replace(part.scenario(self.solver),
                            params=self.simulation_params(q),
                            backend=self.backend))

    def regressors(self, q):
        """Simulate the trace with nonlinear ``q``; return the regressor
        matrix Phi (one column per linear parameter) and the offset F0, so
        that the force is F0 + Phi c for linear parameters c.

        Each column is the diagram's own force output at the simulated
        states with the linear parameters set to a unit vector (Bouc-Wen:
        F(e_j) - F(0); modified: F(c1a = 1, k1 = 0), which the common scale
        multiplies, F(k1 = 1) - F(k1 = 0), and a column of ones for the
        offset f0 = -k1 x0).
        """
        parts = [self._regressors(part, q) for part in self.trace.parts()]
        return (np.concatenate([phi for phi, _ in parts]),
                np.concatenate([offset for _, offset in parts]))

    def _regressors(self, trace, q):
        """:meth:`regressors` over one record of the problem's."""
        diagram = recorded_diagram(self.model, trace)
        scenario = replace(trace.scenario(self.solver),
                           params=self.simulation_params(q),
                           backend=self.backend)
        response = simulate(diagram, scenario,
                            initial_state=self.initial_state(q))
        compiled = flatten(diagram)
        row = compiled.output_labels.index("F")

        def force(values):
            bound = bind(compiled, replace(
                scenario, params={**scenario.params, **values}))
            return bound.outputs(response.time, response.states)[row]

        if self.model != "mbw":
            zero = {name: 0.0 for name in self.linear}
            offset = force(zero)
            columns = [force({**zero, name: 1.0}) - offset
                       for name in self.linear]
        else:
            offset = np.zeros(len(response.time))
            scaled = force({"k1": 0.0, "x0": 0.0})
            columns = [scaled, force({"k1": 1.0, "x0": 0.0}) - scaled]
            if "f0" in self.linear:
                columns.append(np.ones(len(response.time)))
        keep = trace.scored()
        phi = np.column_stack(columns) if columns else np.zeros(
            (len(response.time), 0))
        return phi[keep], offset[keep]

    def project(self, q):
        """Linear parameters of nonlinear ``q`` by bounded linear least
        squares (every one >= 0, but the offset f0, which is free; c1a and
        k1 > 0, so that x0 = -f0 / k1 exists).

        Returns
        -------
        c : ndarray
        residual : ndarray
            Measured minus fitted force (N), one per sample the fit uses
            (:meth:`Trace.scored`).
        phi, offset : ndarray
            As :meth:`regressors`.
        """
        phi, offset = self.regressors(q)
        target = self.trace.fitted_F - offset
        norms = np.linalg.norm(phi, axis=0)
        norms[norms == 0] = 1.0
        low = np.zeros(phi.shape[1])
        if self.model in REVIEWED:
            free = REVIEWED[self.model].free
            low[[k for k, name in enumerate(self.linear)
                 if name in free]] = -np.inf
        if self.model == "mbw":
            low[:2] = 1e-12 * norms[:2]   # c1a, k1 > 0, scaled columns
            low[2:] = -np.inf             # f0
        solution = optimize.lsq_linear(phi / norms, target,
                                       bounds=(low, np.inf), method="bvls")
        # bvls may end a hair's breadth outside a bound (-3e-13 for a
        # damping at 0): the bound is the value
        c = np.maximum(solution.x, low) / norms
        return c, target - phi @ c, phi, offset


_DIAGRAMS = {}


def recorded_diagram(model, trace):
    """The damper driven by ``trace``, built once per process and trace
    content (building the playback's spline costs more than a tenth of a
    run); parameters are passed at simulation time."""
    digest = hashlib.blake2b(digest_size=16)
    for values in (trace.t, trace.x, trace.xdot, trace.i):
        digest.update(np.ascontiguousarray(values).tobytes())
    key = (model, trace.current_hold, digest.hexdigest())
    if key not in _DIAGRAMS:
        if len(_DIAGRAMS) >= 8:
            _DIAGRAMS.pop(next(iter(_DIAGRAMS)))
        _DIAGRAMS[key] = trace.diagram(model)
    return _DIAGRAMS[key]


# ---------------------------------------------------------------------------
# Worker functions (module level, so that sweeps can pickle them)
# ---------------------------------------------------------------------------

def cost(item):
    """(rms, c) of one nonlinear point; inf when the simulation fails."""
    problem, q = item
    try:
        c, residual, _, _ = problem.project(np.asarray(q))
    except (SimulationError, FloatingPointError, ValueError):
        return math.inf, None
    return float(np.sqrt(np.mean(residual ** 2))), c


def residual(item):
    """The projected residual of one nonlinear point (None on failure)."""
    problem, q = item
    try:
        return problem.project(np.asarray(q))[1]
    except (SimulationError, FloatingPointError, ValueError):
        return None


def regressors_at(item):
    """Phi and F0 of one nonlinear point."""
    problem, q = item
    return problem.regressors(np.asarray(q))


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


