"""The neural-network damper trained on a measured record: the
non-parametric model the thesis recommends (Section 5.2), fitted and run
through the same diagram as every other model.

The network (:func:`mrdamper.blocks.networks.network`, in
:func:`mrdamper.diagrams.network.
network_damper`) maps the displacement, the velocity and first-order lags
of the velocity and of the command (:data:`VELOCITY_LAGS_S`,
:data:`COMMAND_LAGS_S`) to the force: a feed-forward network in the manner
of Chang and Roschke (1998), given a memory of its inputs by the lags
instead of by past forces, so that it runs free from the inputs and never
reads a measured force, as the parametric models do.

Training. The lags are the diagram's own states: the diagram is simulated
over the training record (with the network's output unused), and its lag
outputs at the samples are the training features. scikit-learn's
``MLPRegressor`` (two tanh hidden layers of :data:`HIDDEN` units, L-BFGS,
L2 penalty :data:`PENALTY`, at most :data:`MAX_ITERATIONS` iterations on
one BLAS thread, so that a fit is the same every time; inputs and force
standardised over the training samples) fits them to the measured force at the usable samples.
The weights are then the network block's constants, and the model is
scored by simulating that diagram, like any other.
"""

import time
from dataclasses import asdict, dataclass

import numpy as np

from mrdamper.engine.simulation import Solver

#: Time constants of the velocity's lags (s): from a tenth of the motion's
#: fastest period (50 Hz, 20 ms) to twice it, so the network sees where in
#: a stroke it is and how the stroke began.
VELOCITY_LAGS_S = (0.002, 0.005, 0.015, 0.04)
#: Time constants of the command's lags (s): about the current driver's
#: (Spencer et al. 1997's eta = 190 1/s is 5.3 ms) and the field's build-up
#: either side of it.
COMMAND_LAGS_S = (0.003, 0.01, 0.03)
#: Units of each hidden layer.
HIDDEN = (24, 24)
#: scikit-learn's ``alpha``: the L2 penalty on the weights (standardised
#: units).
PENALTY = 1e-4
#: L-BFGS iterations at most: the fit's budget (fixed, so that a run
#: gives the same weights every time).
MAX_ITERATIONS = 600

#: The solver of the lags' run: they are linear and slow against the
#: samples, so the project's default solver is converged far below the
#: force's noise.
LAG_SOLVER = Solver()


@dataclass(frozen=True)
class Network:
    """A trained network damper: the lags' time constants and the weights
    (:func:`mrdamper.blocks.networks.network`)."""
    velocity_lags_s: tuple
    command_lags_s: tuple
    centre: tuple
    scale: tuple
    w1: tuple
    b1: tuple
    w2: tuple
    b2: tuple
    w3: tuple
    b3: float
    force_centre: float
    force_scale: float

    @property
    def parameter_count(self):
        return int(sum(np.size(getattr(self, k)) for k in
                       ("w1", "b1", "w2", "b2", "w3")) + 1)

    def diagram(self):
        """The network damper of these weights
        (:func:`mrdamper.diagrams.network.network_damper`)."""
        from mrdamper.diagrams.network import network_damper
        return network_damper(self, outputs="all")

    def as_json(self):
        return {k: np.asarray(v).tolist() for k, v in asdict(self).items()}

    @classmethod
    def from_json(cls, data):
        return cls(**{k: (float(v) if k in ("b3", "force_centre",
                                            "force_scale")
                          else _tuple(v)) for k, v in data.items()})


def _tuple(value):
    return tuple(_tuple(v) for v in value) if isinstance(value, list) \
        else value


def untrained(velocity_lags_s=VELOCITY_LAGS_S, command_lags_s=COMMAND_LAGS_S,
              hidden=(1, 1)):
    """A network of zero weights: the diagram to compute the lags with."""
    from mrdamper.blocks.networks import FEATURES
    n = len(FEATURES)
    return Network(tuple(velocity_lags_s), tuple(command_lags_s),
                   (0.0,) * n, (1.0,) * n, np.zeros((hidden[0], n)),
                   np.zeros(hidden[0]), np.zeros((hidden[1], hidden[0])),
                   np.zeros(hidden[1]), np.zeros(hidden[1]), 0.0, 0.0, 1.0)


def run(network, record, backend=None, solver=LAG_SOLVER, hold=None):
    """The network damper's response over ``record`` (outputs at its
    samples), from rest, the command played back as ``hold`` says (as
    :func:`mrdamper.studies.validation.response` plays a record by
    default)."""
    from mrdamper.studies.validation import response
    extra = {} if hold is None else {"hold": hold}
    return response(network.diagram(), {}, record, backend, solver, **extra)


def features(record, backend=None, velocity_lags_s=VELOCITY_LAGS_S,
             command_lags_s=COMMAND_LAGS_S):
    """The network's inputs at every sample of ``record``: (samples,
    features), computed by the diagram."""
    from mrdamper.blocks.networks import FEATURES
    response = run(untrained(velocity_lags_s, command_lags_s), record,
                   backend)
    found = {"x": record.x, "xdot": record.xdot}
    return np.column_stack([found[s] if s in found else
                            np.asarray(response.outputs[s])
                            for s in FEATURES])


def train(record, hidden=HIDDEN, penalty=PENALTY, seed=0, backend=None,
          max_iterations=MAX_ITERATIONS):
    """Fit a :class:`Network` to ``record``'s usable samples
    (:attr:`mrdamper.files.measured.Measured.valid`).

    Returns
    -------
    network : Network
    info : dict
        ``fit_time_s``, ``iterations``, ``samples``, ``converged``.
    """
    from sklearn.neural_network import MLPRegressor
    start = time.perf_counter()
    inputs = features(record, backend)[record.valid]
    force = record.F[record.valid]
    centre, scale = inputs.mean(axis=0), inputs.std(axis=0)
    scale[scale == 0] = 1.0
    force_centre, force_scale = float(force.mean()), float(force.std())
    regressor = MLPRegressor(hidden_layer_sizes=tuple(hidden),
                             activation="tanh", solver="lbfgs",
                             alpha=penalty, max_iter=max_iterations,
                             max_fun=4 * max_iterations, tol=1e-9,
                             random_state=seed)
    import warnings
    from sklearn.exceptions import ConvergenceWarning
    from threadpoolctl import threadpool_limits
    # one BLAS thread: the same sums in the same order, the same weights
    with warnings.catch_warnings(), threadpool_limits(limits=1):
        warnings.simplefilter("ignore", ConvergenceWarning)
        regressor.fit((inputs - centre) / scale,
                      (force - force_centre) / force_scale)
    network = from_regressor(regressor, centre, scale, force_centre,
                             force_scale)
    return network, {"fit_time_s": time.perf_counter() - start,
                     "iterations": int(regressor.n_iter_),
                     "samples": int(record.valid.sum()),
                     "converged": bool(regressor.n_iter_ < max_iterations)}


def from_regressor(regressor, centre, scale, force_centre, force_scale,
                   velocity_lags_s=VELOCITY_LAGS_S,
                   command_lags_s=COMMAND_LAGS_S):
    """The :class:`Network` of a fitted scikit-learn ``MLPRegressor`` (two
    tanh hidden layers, one output) whose inputs were standardised by
    ``centre`` and ``scale`` and whose target by ``force_centre`` and
    ``force_scale``."""
    if regressor.activation != "tanh" or len(regressor.coefs_) != 3:
        raise ValueError("the network damper takes two tanh hidden layers")
    (w1, w2, w3), (b1, b2, b3) = regressor.coefs_, regressor.intercepts_
    return Network(tuple(velocity_lags_s), tuple(command_lags_s),
                   tuple(np.asarray(centre, float)),
                   tuple(np.asarray(scale, float)), w1.T, b1, w2.T, b2,
                   w3[:, 0], float(b3[0]), float(force_centre),
                   float(force_scale))
