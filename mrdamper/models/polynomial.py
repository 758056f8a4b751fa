"""The polynomial damper: a polynomial in the velocity for each sign of
the acceleration."""

from mrdamper.models.description import DamperModel, frozen

#: Order of the polynomial: Choi, Lee and Park fit a sixth-order
#: polynomial in the velocity to each loop.
ORDER = 6

#: The coefficients: a_i (mean of the two loops) and b_i (half their
#: difference), each offset ``a`` and slope ``b``; the constant term's
#: offset is the model's f0.
COEFFICIENTS = tuple(
    ["p0b"] + [f"p{i}{s}" for i in range(1, ORDER + 1) for s in "ab"]
    + [f"q{i}{s}" for i in range(ORDER + 1) for s in "ab"])

MODEL = DamperModel(
    key="polynomial",
    title=f"polynomial of order {ORDER}, Choi, Lee and Park 2001",
    source=("S.-B. Choi, S.-K. Lee and Y.-P. Park, \"A hysteresis model "
            "for the field-dependent damping force of a magnetorheological "
            "damper\", Journal of Sound and Vibration 245(2), 375-383, "
            "2001"),
    block="mrdamper.blocks.force_maps:polynomial_force",
    motion=("xdot", "xddot"),
    defaults=frozen({**{name: 0.0 for name in COEFFICIENTS},
                     "p1a": 2000.0, "p1b": 500.0, "q0a": 100.0,
                     "q0b": 300.0, "f0": 0.0, "eta": 190.0}),
    units=frozen({"p0b": "N/A", "q0a": "N", "q0b": "N/A",
                  **{f"{c}{i}{s}": f"N (s/m)^{i}" + ("/A" if s == "b"
                                                      else "")
                     for c in "pq" for i in range(1, ORDER + 1)
                     for s in "ab"}}),
    ranges=frozen({}),
    linear=COEFFICIENTS + ("f0",),
    searched=frozen({}),
    free=COEFFICIENTS + ("f0",),
    fit_rank=2)
