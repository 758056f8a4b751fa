"""The modified Bouc-Wen parameters Spencer, Dyke, Sain and Carlson
published for their prototype MR damper, the damper of the measured
records the project carries (:mod:`mrdamper.constants.records`):

    B. F. Spencer Jr., S. J. Dyke, M. K. Sain and J. D. Carlson,
    "Phenomenological model for magnetorheological dampers", Journal of
    Engineering Mechanics 123(3), 230-238, 1997 (their Table 1, fitted
    over 0-2.25 V).

Their model is the one the thesis's Eq 2.5-2.8 write, with the command a
voltage v to the current driver: u' = -eta (u - v), and alpha, c0, c1
affine in u. They print N, cm, s and V, with z in cm; :data:`PRINTED`
holds those values, :data:`MODIFIED_BOUC_WEN` the same in SI (z in m, so
alpha in N/m, gamma and beta in 1/m^2), converted by :func:`to_si` below,
and keyed as the project's modified model (Table 3.1's names).
"""

from types import MappingProxyType

#: Their Table 1, as printed: name -> (value, unit).
PRINTED = MappingProxyType({
    "c0a": (21.0, "N s/cm"), "c0b": (3.50, "N s/(cm V)"),
    "k0": (46.9, "N/cm"),
    "c1a": (283.0, "N s/cm"), "c1b": (2.95, "N s/(cm V)"),
    "k1": (5.00, "N/cm"), "x0": (14.3, "cm"),
    "alpha_a": (140.0, "N/cm"), "alpha_b": (695.0, "N/(cm V)"),
    "gamma": (363.0, "cm^-2"), "beta": (363.0, "cm^-2"),
    "A": (301.0, "-"), "n": (2.0, "-"), "eta": (190.0, "1/s"),
})

#: Factor from each printed unit to SI (per V stays per V).
TO_SI = MappingProxyType({
    "N s/cm": 100.0, "N s/(cm V)": 100.0, "N/cm": 100.0, "N/(cm V)": 100.0,
    "cm": 0.01, "cm^-2": 1e4, "-": 1.0, "1/s": 1.0,
})


def to_si(printed):
    """``{name: (value, unit)}`` -> ``{name: value in SI}``."""
    return {name: value * TO_SI[unit] for name, (value, unit) in
            printed.items()}


#: :data:`PRINTED` in SI, as the modified model's parameters.
MODIFIED_BOUC_WEN = MappingProxyType(to_si(PRINTED))

#: The unit of the command these parameters take: a driver voltage.
COMMAND_UNIT = "V"

#: How commands name this parameter set (``validate --params spencer1997``).
NAME = "spencer1997"

#: What the set is, where a run names its parameters.
SOURCE = ("Spencer, Dyke, Sain and Carlson 1997, Table 1 (modified "
          "Bouc-Wen, fitted over 0-2.25 V)")

#: The command range it was fitted over (V): the driver's.
FITTED_COMMANDS_V = (0.0, 2.25)
