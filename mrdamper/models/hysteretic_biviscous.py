"""The hysteretic bi-viscous damper: the bi-viscous band shifted along
the velocity by the sign of the acceleration."""

from mrdamper.models.biviscous import YIELD_VELOCITY
from mrdamper.models.description import DamperModel, frozen

MODEL = DamperModel(
    key="hysteretic_biviscous",
    title="hysteretic bi-viscous, Wereley, Pang and Kamath 1998",
    source=("N. M. Wereley, L. Pang and G. M. Kamath, \"Idealized "
            "hysteresis modeling of electrorheological and "
            "magnetorheological dampers\", Journal of Intelligent Material "
            "Systems and Structures 9, 642-649, 1998"),
    block="mrdamper.blocks.force_maps:hysteretic_biviscous_force",
    motion=("xdot", "xddot"),
    defaults=frozen({"c_pra": 2.0e4, "c_prb": 3.0e4, "c_poa": 2000.0,
                     "c_pob": 500.0,
                     "vy": 0.02,     # half-width of the pre-yield band
                     "vd": 0.005,    # its shift, m/s
                     "f0": 0.0, "eta": 190.0}),
    units=frozen({"c_pra": "N s/m", "c_prb": "N s/m/A", "c_poa": "N s/m",
                  "c_pob": "N s/m/A", "vy": "m/s", "vd": "m/s"}),
    ranges=frozen({**{name: ("at_least", 0.0)
                      for name in ("c_pra", "c_prb", "c_poa", "c_pob")},
                   "vy": ("above", 0.0), "vd": ("at_least", 0.0)}),
    linear=("c_pra", "c_prb", "c_poa", "c_pob", "f0"),
    searched=frozen({"log10_vy": YIELD_VELOCITY,
                     "log10_vd": (-5.0, -0.5, "pre-yield band's shift vd "
                                              "from 1e-5 to 0.3 m/s")}),
    fit_rank=1)
