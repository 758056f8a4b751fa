"""Every ISO 8608 number the project uses, in one place, and the road
spectra they define.

Source: ISO 8608:1995 (second edition 2016), *Mechanical vibration - Road
surface profiles - Reporting of measured data*. The standard fits a
measured profile's displacement power spectral density to

    Gd(n) = Gd(n0) (n / n0)^-w,     n0 = 0.1 cycles/m, w = 2,

and classes roads A (very good) to H (very poor) by Gd(n0): each class
spans a factor 4, from half to double its geometric mean.

Two pitfalls of codes that generate ISO 8608 roads, avoided here:

- **The class's upper limit.** Taking Gd(n0) = 32e-6 m^3 for class A (its
  upper limit) instead of the geometric mean 16e-6 m^3 doubles the PSD and
  makes every RMS sqrt(2) too large. :data:`GD_N0` is the geometric mean.
- **The angular form.** ISO 8608 also gives the PSD per angular spatial
  frequency Omega = 2 pi n (rad/m), Gd(Omega) = Gd(Omega0) (Omega /
  Omega0)^-w, with Omega0 = 1 rad/m and Gd(Omega0) = 2 pi n0^2 Gd(n0)
  (1e-6 m^3 for class A, not 16e-6). Using Gd(n0) with Omega, or a PSD per
  rad/m integrated over cycles/m, is off by factors of 2 pi or more.
  Everything here is in cycles/m and one-sided: the variance is the
  integral of Gd(n) dn from 0 to infinity.
"""

import math
from types import MappingProxyType

from mrdamper.constants.errors import InputError

#: ISO 8608, reference spatial frequency n0 (cycles/m).
N0 = 0.1

#: ISO 8608, the waviness w (the PSD's slope on log-log axes) of its
#: classification.
WAVINESS = 2.0

#: ISO 8608 classification: the geometric mean of each class's degree of
#: roughness Gd(n0) (m^3, i.e. m^2 per cycle/m) at n0 = 0.1 cycles/m. The
#: standard prints 16, 64, ..., 262144 x 1e-6 m^3; each class's limits are
#: half and double these (A: below 32, B: 32 to 128, ...).
GD_N0 = MappingProxyType({
    "A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6,
    "E": 4096e-6, "F": 16384e-6, "G": 65536e-6, "H": 262144e-6,
})

#: The road classes, best to worst.
CLASSES = tuple(GD_N0)

#: The class limits relative to the geometric mean (ISO 8608: half and
#: double).
CLASS_LIMITS = (0.5, 2.0)

#: Spatial-frequency band of the generated profiles (cycles/m): ISO 8608's
#: classification range, the eight octave bands centred on 1/64 ... 2
#: cycles/m, from 1/64 / sqrt(2) = 0.0110 to 2 sqrt(2) = 2.83 cycles/m
#: (wavelengths 91 m to 0.35 m). ISO 8608:2016's notes on the reported
#: range: for on-road vehicles the lower limit need not be below 0.01
#: cycles/m, and the tyre's enveloping filters the shorter wavelengths.
N_LOW = 0.011
N_HIGH = 2.83


def check_class(road_class):
    """``road_class`` as one of :data:`CLASSES`, else :class:`InputError`."""
    if road_class not in GD_N0:
        raise InputError(f"road class must be one of {', '.join(CLASSES)} "
                         f"(ISO 8608), got {road_class!r}")
    return road_class


def displacement_psd(n, road_class):
    """One-sided displacement PSD Gd(n) = Gd(n0) (n / n0)^-2 (m^3, i.e.
    m^2 per cycle/m) at spatial frequency ``n`` (cycles/m, > 0; a number or
    an array), the class's geometric-mean Gd(n0) (not its upper limit)."""
    return GD_N0[check_class(road_class)] * (n / N0) ** -WAVINESS


def temporal_psd(f, road_class, speed):
    """One-sided PSD of the road displacement under a wheel at constant
    ``speed`` v (m/s), at temporal frequency ``f`` (Hz, > 0): with n = f / v
    and Gd(n) dn = G(f) df,

        G(f) = Gd(n0) n0^2 v / f^2     (m^2/Hz).
    """
    return GD_N0[check_class(road_class)] * N0 ** 2 * speed / f ** 2


def road_velocity_psd(road_class, speed):
    """The road velocity's one-sided PSD, white for w = 2:
    (2 pi f)^2 G(f) = 4 pi^2 Gd(n0) n0^2 v  ((m/s)^2/Hz).

    A linear model x' = A x + B zr_dot driven by it has the stationary
    covariance P of A P + P A^T + W B B^T = 0 with W half this (the
    two-sided density, the intensity of E[w(t) w(s)] = W delta(t - s)); an
    output y = H zr_dot has the variance this times the integral of
    |H(f)|^2 over f >= 0."""
    return 4 * math.pi ** 2 * GD_N0[check_class(road_class)] * N0 ** 2 * speed


def band_rms(road_class, n_low=N_LOW, n_high=N_HIGH):
    """RMS displacement (m) of the class's PSD between ``n_low`` and
    ``n_high`` (cycles/m), in closed form:

        sigma^2 = integral Gd(n0) n0^2 / n^2 dn = Gd(n0) n0^2 (1/n_low - 1/n_high).
    """
    if not 0 < n_low < n_high:
        raise InputError(f"the band needs 0 < n_low < n_high (cycles/m), got "
                         f"{n_low} and {n_high}")
    g = GD_N0[check_class(road_class)]
    return math.sqrt(g * N0 ** 2 * (1.0 / n_low - 1.0 / n_high))
