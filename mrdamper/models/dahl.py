"""The viscous-plus-Dahl damper, the friction model other labs fit to
small MR dampers (not of the thesis's review)."""

from mrdamper.models.description import (FRICTION_RATE, FRICTION_STATE,
                                         DamperModel, frozen)

MODEL = DamperModel(
    key="dahl",
    title="viscous plus Dahl friction, Ikhouane and Dyke 2007",
    source=("F. Ikhouane and S. J. Dyke, \"Modeling and identification of "
            "a shear mode magnetorheological damper\", Smart Materials and "
            "Structures 16, 605-616, 2007: F = (kx_a + kx_b v) xdot + "
            "(kw_a + kw_b v) w, w' = rho (xdot - |xdot| w) (the form "
            "as the project's notes and its issue quote it; neither the "
            "paper's text nor a review quoting its equations was at hand "
            "to check it against), and an offset f0 of the project's, as "
            "every model here has"),
    block="mrdamper.blocks.friction:dahl_force",
    motion=("xdot",),
    defaults=frozen({"kx_a": 2000.0, "kx_b": 500.0,  # viscous, N s/m
                     "kw_a": 100.0, "kw_b": 300.0,   # friction force, N
                     "rho": 300.0,                   # 1/m: 95 % in 1 cm
                     "f0": 0.0, "eta": 190.0}),
    units=frozen({"kx_a": "N s/m", "kx_b": "N s/m/A", "kw_a": "N",
                  "kw_b": "N/A", "rho": "1/m"}),
    ranges=frozen({**{name: ("at_least", 0.0)
                      for name in ("kx_a", "kx_b", "kw_a", "kw_b")},
                   "rho": ("above", 0.0)}),
    linear=("kx_a", "kx_b", "kw_a", "kw_b", "f0"),
    searched=frozen({"log10_rho": FRICTION_RATE}),
    states=("mrdamper.blocks.friction:friction_state",),
    initial=frozen({"w0": FRICTION_STATE}),
    fit_rank=7)
