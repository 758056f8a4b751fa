"""Which outputs of a leaf its inputs feed through, so that a loop is an
algebraic loop only where it passes through such a pair
(:mod:`mrdamper.engine.fastpath` orders the evaluation by it): a block's
declaration, a ``StateSpace``'s D, a user's output function probed.
"""

import numpy as np
import control as ct

from mrdamper.blocks import block_of
from mrdamper.engine import interconnects

#: Random points per scale at which :func:`probed_feedthrough` evaluates
#: an output function, and the scales of the states and inputs there.
PROBE_POINTS, PROBE_SCALES = 4, (1e-3, 1.0, 1e3)


def feedthrough(leaf, params=None):
    """Which inputs of a leaf reach which of its outputs at the same time:
    a bool array (noutputs, ninputs). See the module docstring for the
    rule; ``params`` are the leaf's parameters (its own by default), with
    which the user's output function is probed."""
    shape = (leaf.noutputs, leaf.ninputs)
    output = interconnects.leaf_functions(leaf)[1]
    if leaf.nstates and output is None:
        return np.zeros(shape, dtype=bool)
    if isinstance(leaf, ct.StateSpace):
        return np.asarray(leaf.D != 0, dtype=bool).reshape(shape)
    if block_of(leaf) is not None or output is None:
        return np.ones(shape, dtype=bool)
    return probed_feedthrough(leaf, output, dict(
        leaf.params if params is None else params))


def probed_feedthrough(leaf, output, params):
    """Which inputs feed through ``output`` (a leaf's ``outfcn``), found by
    evaluation: at :data:`PROBE_POINTS` random points (fixed seed) of each
    of :data:`PROBE_SCALES` (states, inputs and a time in [0, 10] s), input
    j is drawn anew, alone, and output i counts as fed from it where its
    value changed. A new draw rather than a small step, so a switch
    (``sign(u)``) or a saturation is seen on either side. Where the
    function raises, or gives the wrong number of outputs, every input
    feeds through."""
    rng = np.random.default_rng(20240533)
    found = np.zeros((leaf.noutputs, leaf.ninputs), dtype=bool)

    def value(t, x, u):
        y = np.asarray(output(t, x, u, params), dtype=float).reshape(-1)
        if y.size != leaf.noutputs:
            raise ValueError("wrong number of outputs")
        return y

    try:
        with np.errstate(all="ignore"):
            for scale in PROBE_SCALES:
                for _ in range(PROBE_POINTS):
                    t = float(rng.uniform(0.0, 10.0))
                    x = rng.normal(size=leaf.nstates) * scale
                    u = rng.normal(size=leaf.ninputs) * scale
                    y = value(t, x, u)
                    for j in range(leaf.ninputs):
                        other = u.copy()
                        other[j] = rng.normal() * scale
                        z = value(t, x, other)
                        same = (y == z) | (np.isnan(y) & np.isnan(z))
                        found[:, j] |= ~same
    except Exception:
        return np.ones_like(found)
    return found


def feeds_through(leaf, params=None):
    """Whether any input of a leaf reaches an output at the same time
    (:func:`feedthrough`)."""
    return bool(feedthrough(leaf, params).any())
