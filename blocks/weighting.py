"""Frequency weightings: linear filters applied to a measured signal, as
python-control transfer functions (a Simulink Transfer Fcn block).

A weighting is not part of a vehicle's dynamics: it turns a simulated or
measured acceleration into the number a standard asks for
(:func:`mrdamper.studies.ridemetrics.weighted_rms`).
"""

import math

import control as ct

from mrdamper.constants.iso2631 import WK


def _quadratic(omega, q):
    """1 + s/(q omega) + s^2/omega^2 as coefficients, highest power first."""
    return [1.0 / omega ** 2, 1.0 / (q * omega), 1.0]


def wk_weighting(params=None, name="wk"):
    """The ISO 2631-1 Wk weighting (vertical whole-body acceleration).

    Signals
    -------
    inputs : ``a`` acceleration (m/s^2)
    outputs : ``a_wk`` Wk-weighted acceleration (m/s^2)
    params : ``f1, Q1, f2, Q2, f3, f4, Q4, f5, Q5, f6, Q6`` (Hz, -), default
        :data:`mrdamper.constants.iso2631.WK` (ISO 2631-1:1997 Annex A)

    Equations
    ---------
    H(s) = Hh(s) Hl(s) Ht(s) Hs(s), with w_k = 2 pi f_k and

    - high pass (band limit)  Hh = 1 / (1 + w1/(Q1 s) + w1^2/s^2)
    - low pass (band limit)   Hl = 1 / (1 + s/(Q2 w2) + s^2/w2^2)
    - acceleration-velocity transition
      Ht = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
    - upward step
      Hs = (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) (w5/w6)^2

    so that Hs is 1 at high frequency and (w5/w6)^2 = 0.50 at low; the
    magnitude is then ISO 2631-1 Table 3's Wk column (``tests/
    test_ridemetrics.py`` compares every one-third-octave value). The
    filter is of order 8, proper (no direct feedthrough) and stable.

    Returns
    -------
    control.TransferFunction
        Named ``name``, input ``a``, output ``a_wk``.
    """
    p = {**WK, **(params or {})}
    w = {k: 2 * math.pi * p[f"f{k}"] for k in range(1, 7)}
    quadratic = _quadratic
    step = (w[5] / w[6]) ** 2
    sections = [
        # Hh, top and bottom multiplied by s^2 / w1^2
        ([1.0 / w[1] ** 2, 0.0, 0.0], quadratic(w[1], p["Q1"])),
        ([1.0], quadratic(w[2], p["Q2"])),                        # Hl
        ([1.0 / w[3], 1.0], quadratic(w[4], p["Q4"])),            # Ht
        ([step * c for c in quadratic(w[5], p["Q5"])],
         quadratic(w[6], p["Q6"])),                               # Hs
    ]
    h = ct.tf([1.0], [1.0])
    for num, den in sections:
        h = h * ct.tf(num, den)
    return ct.tf(h.num[0][0], h.den[0][0], inputs="a", outputs="a_wk",
                 name=name)
