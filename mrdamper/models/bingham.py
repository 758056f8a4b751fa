"""The Bingham damper: Coulomb friction plus viscous damping."""

from mrdamper.models.description import DamperModel, frozen

MODEL = DamperModel(
    key="bingham",
    title="Bingham, Stanway et al. 1987",
    source=("W. Stanway, J. L. Sproston and N. G. Stevens, \"Non-linear "
            "modelling of an electro-rheological vibration damper\", "
            "Journal of Electrostatics 20, 167-184, 1987"),
    block="mrdamper.blocks.force_maps:bingham_force",
    motion=("xdot",),
    # round values of the size of Spencer et al. 1997's prototype (about
    # 1.5 kN at 2.25 V and 0.2 m/s), not the paper's, which fits another
    # damper: identify fits them
    defaults=frozen({"fca": 100.0, "fcb": 300.0,     # N, N per command
                     "c0a": 2000.0, "c0b": 500.0,    # N s/m, per command
                     "f0": 0.0, "eta": 190.0}),
    units=frozen({"fca": "N", "fcb": "N/A", "c0a": "N s/m",
                  "c0b": "N s/m/A"}),
    ranges=frozen({name: ("at_least", 0.0)
                   for name in ("fca", "fcb", "c0a", "c0b")}),
    linear=("fca", "fcb", "c0a", "c0b", "f0"),
    searched=frozen({}),
    fit_rank=9)
