"""Blocks of the neural-network damper (a non-parametric model, thesis
Section 5.2): first-order lags that give the network a memory of its
inputs, and the network's forward pass.

The network never sees a force: its inputs are the piston's displacement
and velocity, and lags of the velocity and of the command, all computed
from the record's inputs by the diagram (:mod:`mrdamper.diagrams.network`).
"""

import math

import numpy as np

from mrdamper.blocks import Block, leaf

#: The network's input signals, in the order its weights take them: the
#: displacement, the velocity, four lags of the velocity and three of the
#: command (:data:`LAGS`).
FEATURES = ("x", "xdot", "xdot_lag1", "xdot_lag2", "xdot_lag3", "xdot_lag4",
            "i_lag1", "i_lag2", "i_lag3")


def lag_rate(s, v, tau):
    """ds/dt of a first-order lag."""
    return (v - s) / tau


def lag(tau, signal, output, name=None):
    """First-order lag of ``signal`` with time constant ``tau`` (s).

    Signals
    -------
    inputs : ``signal``
    outputs : ``output`` (the state)
    constants : ``tau`` (s)

    Equation
    --------
    d output/dt = (signal - output) / tau

    The same equation as the current filter (Eq 2.4) with eta = 1 / tau;
    the network's memory of its inputs.
    """
    block = Block("mrdamper.blocks.networks.lag",
                  (f"d{output}/dt = ({signal} - {output}) / tau, "
                   f"tau = {tau:g} s",),
                  update=lag_rate, constants=(float(tau),))
    return leaf(block, inputs=[signal], outputs=[output], states=[output],
                name=name or f"lag_{output}")


def dense_tanh(values, weights, bias):
    """tanh(weights @ values + bias) for one layer (loops, as numba
    compiles them on scalars)."""
    rows, columns = weights.shape
    out = np.empty(rows)
    for r in range(rows):
        total = bias[r]
        for c in range(columns):
            total += weights[r, c] * values[c]
        out[r] = math.tanh(total)
    return out


def network_force(f0, f1, f2, f3, f4, f5, f6, f7, f8, centre, scale, w1, b1,
                  w2, b2, w3, b3, force_centre, force_scale):
    """The force of a two-hidden-layer tanh network of the
    :data:`FEATURES`, standardised by ``centre`` and ``scale``."""
    raw = (f0, f1, f2, f3, f4, f5, f6, f7, f8)
    values = np.empty(len(raw))
    for k in range(len(raw)):
        values[k] = (raw[k] - centre[k]) / scale[k]
    hidden = dense_tanh(dense_tanh(values, w1, b1), w2, b2)
    total = b3
    for k in range(len(hidden)):
        total += w3[k] * hidden[k]
    return force_centre + force_scale * total


def network_force_array(f0, f1, f2, f3, f4, f5, f6, f7, f8, centre, scale,
                        w1, b1, w2, b2, w3, b3, force_centre, force_scale):
    """:func:`network_force` at many times (rows of values), as matrix
    products."""
    values = (np.array([np.broadcast_to(f, np.shape(f0)) for f in
                        (f0, f1, f2, f3, f4, f5, f6, f7, f8)]).T
              - centre) / scale
    hidden = np.tanh(np.tanh(values @ w1.T + b1) @ w2.T + b2)
    return force_centre + force_scale * (hidden @ w3 + b3)


def network(weights, name="network"):
    """The network's forward pass: force from the :data:`FEATURES`.

    Signals
    -------
    inputs : the :data:`FEATURES`
    outputs : ``F`` damper force (N)
    constants : the weights (:class:`mrdamper.studies.networks.Network`
        fields ``centre``, ``scale``, ``w1``, ``b1``, ``w2``, ``b2``,
        ``w3``, ``b3``, ``force_centre``, ``force_scale``)

    Equation
    --------
    v = (features - centre) / scale
    h1 = tanh(W1 v + b1), h2 = tanh(W2 h1 + b2)
    F = force_centre + force_scale (w3 . h2 + b3)

    Smooth in every input: no discontinuity to declare.
    """
    w = weights
    constants = (np.asarray(w.centre, float), np.asarray(w.scale, float),
                 np.asarray(w.w1, float), np.asarray(w.b1, float),
                 np.asarray(w.w2, float), np.asarray(w.b2, float),
                 np.asarray(w.w3, float), float(w.b3),
                 float(w.force_centre), float(w.force_scale))
    block = Block("mrdamper.blocks.networks.network",
                  ("v = (features - centre) / scale",
                   "F = force_centre + force_scale (w3 . tanh(W2 tanh(W1 v "
                   "+ b1) + b2) + b3)"),
                  output=network_force, constants=constants,
                  vectorized=True, array_output=network_force_array)
    return leaf(block, inputs=list(FEATURES), outputs=["F"], name=name)
