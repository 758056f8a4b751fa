"""The neural-network damper: the inputs' lags feeding the network's
forward pass, in place of the Bouc-Wen model of Fig 3.11::

    i    --> [lag tau_c1] --> i_lag1 ----\\
         --> [lag tau_c2] --> i_lag2 -----\\
         --> [lag tau_c3] --> i_lag3 ------> [network] --> F
    xdot --> [lag tau_v1..4] --> xdot_lag1..4 --/
    x, xdot -------------------------------------/

Inputs ``i`` (the command: a current, or a driver voltage), ``x``,
``xdot``, as every damper of :data:`mrdamper.engine.runs.DAMPERS`; output
``F``, and the lags on request. No force enters: the network runs free from the
inputs.
"""

import control as ct

from mrdamper.blocks.networks import FEATURES, lag, network
from mrdamper.diagrams import DEFAULT_OUTPUTS, damper_outputs, unread_outputs


def network_damper(weights, name="network_damper", outputs=DEFAULT_OUTPUTS):
    """The diagram of a trained network (``weights``: a
    :class:`mrdamper.studies.networks.Network`, whose ``velocity_lags_s``
    and ``command_lags_s`` are the lags' time constants); output ``F``,
    or the signals ``outputs`` names of ``F`` and the lags (``"all"``).
    ``F`` has the other dampers' sign, positive resisting extension, as
    the records it is trained on are read (docs/conventions.md, "Sign of
    F")."""
    lags = [lag(tau, "xdot", f"xdot_lag{k}") for k, tau in
            enumerate(weights.velocity_lags_s, start=1)]
    lags += [lag(tau, "i", f"i_lag{k}") for k, tau in
             enumerate(weights.command_lags_s, start=1)]
    signals = ["F"] + [s for s in FEATURES if "_lag" in s]
    outputs = damper_outputs(outputs, signals, "network damper")
    subsystems = lags + [network(weights)]
    return ct.interconnect(
        subsystems, inplist=["i", "x", "xdot"], inputs=["i", "x", "xdot"],
        outlist=outputs, outputs=outputs,
        ignore_outputs=unread_outputs(subsystems, signals, outputs),
        name=name)
