"""A LuGre-type damper: a bristle deflection with a command-dependent
stiffness, its micro-damping and a viscous term."""

from mrdamper.models.description import (FRICTION_RATE, FRICTION_STATE,
                                         DamperModel, frozen)

MODEL = DamperModel(
    key="lugre",
    title="LuGre-type friction, after Jiménez and Álvarez-Icaza 2005",
    source=("after R. Jiménez and L. Álvarez-Icaza, \"LuGre friction model "
            "for a magnetorheological damper\", Structural Control and "
            "Health Monitoring 12, 91-116, 2005: z' = xdot - sigma_0 a_0 "
            "|xdot| z, F = (sigma_a + sigma_0 v) z + sigma_1 z' + (sigma_2 + "
            "sigma_b v) xdot, as reviews quote it (the paper's text was not "
            "at hand to check it against, nor whether its state's rate "
            "varies with the command; here it does not), written with "
            "rho = sigma_0 a_0, kz_a, kz_b = sigma_a, sigma_0, c_a, c_b = "
            "sigma_2, sigma_b and an offset f0"),
    block="mrdamper.blocks.friction:lugre_force",
    motion=("xdot",),
    defaults=frozen({"kz_a": 3.0e4, "kz_b": 9.0e4,   # N/m, per command
                     "sigma_1": 100.0,               # N s/m
                     "c_a": 2000.0, "c_b": 500.0,    # viscous, N s/m
                     "rho": 300.0,                   # 1/m
                     "f0": 0.0, "eta": 190.0}),
    units=frozen({"kz_a": "N/m", "kz_b": "N/m/A", "sigma_1": "N s/m",
                  "c_a": "N s/m", "c_b": "N s/m/A", "rho": "1/m"}),
    ranges=frozen({**{name: ("at_least", 0.0)
                      for name in ("kz_a", "kz_b", "sigma_1", "c_a", "c_b")},
                   "rho": ("above", 0.0)}),
    linear=("kz_a", "kz_b", "sigma_1", "c_a", "c_b", "f0"),
    searched=frozen({"log10_rho": FRICTION_RATE}),
    states=("mrdamper.blocks.friction:friction_state",),
    initial=frozen({"w0": FRICTION_STATE}),
    fit_rank=8)
