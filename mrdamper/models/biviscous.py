"""The nonlinear bi-viscous damper: a pre-yield and a post-yield
damping, continuous at the yield."""

from mrdamper.models.description import DamperModel, frozen

#: The yield velocity's search box (shared with the hysteretic model).
YIELD_VELOCITY = (-4.0, 0.0, "yield velocity vy from 1e-4 to 1 m/s")

MODEL = DamperModel(
    key="biviscous",
    title="nonlinear bi-viscous, Stanway et al. 1996",
    source=("R. Stanway, J. L. Sproston and A. K. El-Wahed, "
            "\"Applications of electro-rheological fluids in vibration "
            "control: a survey\", Smart Materials and Structures 5, "
            "464-482, 1996 (the nonlinear bi-viscous model)"),
    block="mrdamper.blocks.force_maps:biviscous_force",
    motion=("xdot",),
    defaults=frozen({"c_pra": 2.0e4, "c_prb": 3.0e4,  # pre-yield, N s/m
                     "c_poa": 2000.0, "c_pob": 500.0,  # post-yield, N s/m
                     "vy": 0.02,                       # yield velocity, m/s
                     "f0": 0.0, "eta": 190.0}),
    units=frozen({"c_pra": "N s/m", "c_prb": "N s/m/A", "c_poa": "N s/m",
                  "c_pob": "N s/m/A", "vy": "m/s"}),
    ranges=frozen({**{name: ("at_least", 0.0)
                      for name in ("c_pra", "c_prb", "c_poa", "c_pob")},
                   "vy": ("above", 0.0)}),
    linear=("c_pra", "c_prb", "c_poa", "c_pob", "f0"),
    searched=frozen({"log10_vy": YIELD_VELOCITY}),
    fit_rank=6)
