"""The hyperbolic tangent damper: viscous, spring and a tanh-shaped
hysteresis."""

import math

from mrdamper.models.description import DamperModel, frozen

MODEL = DamperModel(
    key="tanh",
    title="hyperbolic tangent, Kwok et al. 2006",
    source=("N. M. Kwok, Q. P. Ha, T. H. Nguyen, J. Li and B. Samali, \"A "
            "novel hysteretic model for magnetorheological fluid dampers "
            "and parameter identification using particle swarm "
            "optimization\", Sensors and Actuators A 132, 441-451, 2006"),
    block="mrdamper.blocks.force_maps:tanh_force",
    motion=("x", "xdot"),
    defaults=frozen({"ca": 2000.0, "cb": 500.0,           # N s/m
                     "k": 500.0,                          # N/m
                     "alpha_a": 100.0, "alpha_b": 300.0,  # N
                     "tanh_beta": 100.0,                  # s/m
                     "tanh_delta": 0.1,                   # -
                     "f0": 0.0, "eta": 190.0}),
    units=frozen({"ca": "N s/m", "cb": "N s/m/A", "k": "N/m",
                  "alpha_a": "N", "alpha_b": "N/A", "tanh_beta": "s/m",
                  "tanh_delta": "-"}),
    ranges=frozen({**{name: ("at_least", 0.0) for name in
                      ("ca", "cb", "k", "alpha_a", "alpha_b")},
                   "tanh_beta": ("at_least", 0.0)}),
    linear=("ca", "cb", "k", "alpha_a", "alpha_b", "f0"),
    searched=frozen({
        "log10_tanh_beta": (0.0, 4.0, "tanh slope beta from 1 to 1e4 s/m"),
        "tanh_delta": (-3.0, 3.0, "tanh shift delta from -3 to 3")}),
    offset=("x0 = -f0/k",
            lambda p: -p["f0"] / p["k"] if p["k"] > 0 else math.inf),
    fit_rank=5)
