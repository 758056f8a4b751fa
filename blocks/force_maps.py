"""Static maps: the damper force of the models the thesis's Chapter 2
reviews beside the Bouc-Wen ones (sources, defaults and fits in their
descriptions, :mod:`mrdamper.models`).

Each block takes the filtered command ``u`` (Eq 2.4's state, in the
command's unit: a current or a driver voltage) and the motion, and gives
the force ``F``. Its command-dependent coefficients are affine in u,
``c = c_a + c_b u`` as Eq 2.3 writes them. Every model has a force offset
``f0`` (the measured force's offset at rest: an accumulator's preload, a
transducer's zero).

Each force is affine in most of its coefficients once a few are given
(the yield velocities, the tanh's slope): the identification solves
those by linear least squares (:mod:`mrdamper.studies.identification`).

Discontinuities, declared as crossings: the force jumps where a sign
changes (sgn(xdot), sgn(x), sgn(xddot)) and kinks at a yield velocity.
No state of a damper diagram depends on its force, but a loop or a
quarter car around it integrates it.
"""

import numpy as np

from mrdamper.blocks import Block, Crossing, leaf
from mrdamper.models import polynomial

POLYNOMIAL_COEFFICIENTS, POLYNOMIAL_ORDER = (polynomial.COEFFICIENTS,
                                             polynomial.ORDER)


def bingham_sum(u, xdot, fca, fcb, c0a, c0b, f0):
    """The Bingham force: Coulomb friction plus viscous damping."""
    return ((fca + fcb * u) * np.sign(xdot) + (c0a + c0b * u) * xdot
            + f0)


def bingham_force(params=None, name="force"):
    """Bingham model (Stanway, Sproston and Stevens 1987).

    Signals
    -------
    inputs : ``u`` filtered command, ``xdot`` (m/s)
    outputs : ``F`` (N)
    params : ``fca``, ``fcb`` (N, per unit of command), ``c0a``, ``c0b``
        (N s/m, per unit of command), ``f0`` (N)

    Equation
    --------
    F = fc(u) sgn(xdot) + c0(u) xdot + f0,  fc = fca + fcb u,
    c0 = c0a + c0b u

    Discontinuity: F jumps by 2 fc where xdot changes sign.
    """
    block = Block("mrdamper.blocks.force_maps.bingham_force",
                  ("F = (fca + fcb u) sgn(xdot) + (c0a + c0b u) xdot + f0",),
                  output=bingham_sum,
                  params=("fca", "fcb", "c0a", "c0b", "f0"), vectorized=True,
                  crossings=lambda p: (Crossing("xdot", 0.0),))
    return leaf(block, inputs=["u", "xdot"], outputs=["F"], params=params,
                name=name)


def biviscous_band(v, c_pr, c_po, vy):
    """c_pr v inside the pre-yield band |v| <= vy, continued with slope
    c_po outside it: c_pr clip(v, -vy, vy) + c_po (v - clip(v, -vy, vy))."""
    inside = np.minimum(np.maximum(v, -vy), vy)
    return c_pr * inside + c_po * (v - inside)


def biviscous_sum(u, xdot, c_pra, c_prb, c_poa, c_pob, vy, f0):
    """The nonlinear bi-viscous force."""
    return biviscous_band(xdot, c_pra + c_prb * u, c_poa + c_pob * u,
                          vy) + f0


def biviscous_force(params=None, name="force"):
    """Nonlinear bi-viscous model (Stanway, Sproston and El-Wahed 1996).

    Pre-yield damping c_pr while |F| is below the yield force fy, post-yield
    damping c_po above it, continuous at the yield. Written with the yield
    velocity vy = fy / c_pr, so that F is linear in c_pr and c_po (the
    yield force fy = c_pr(u) vy is then affine in u too):

    Signals
    -------
    inputs : ``u`` filtered command, ``xdot`` (m/s)
    outputs : ``F`` (N)
    params : ``c_pra``, ``c_prb``, ``c_poa``, ``c_pob`` (N s/m, per unit
        of command), ``vy`` (m/s, > 0), ``f0`` (N)

    Equation
    --------
    F = c_pr xdot                                     |xdot| <= vy
    F = c_po xdot + fy (1 - c_po / c_pr) sgn(xdot)    |xdot| > vy
    with fy = c_pr vy, c_pr = c_pra + c_prb u, c_po = c_poa + c_pob u,
    plus f0.

    Discontinuity: F kinks where xdot crosses +-vy.
    """
    block = Block("mrdamper.blocks.force_maps.biviscous_force",
                  ("F = c_pr clip(xdot, -vy, vy) + c_po (xdot - clip(xdot, "
                   "-vy, vy)) + f0",
                   "c_pr = c_pra + c_prb u, c_po = c_poa + c_pob u, "
                   "fy = c_pr vy"),
                  output=biviscous_sum,
                  params=("c_pra", "c_prb", "c_poa", "c_pob", "vy", "f0"),
                  vectorized=True,
                  crossings=lambda p: (Crossing("xdot", p["vy"]),
                                       Crossing("xdot", -p["vy"])))
    return leaf(block, inputs=["u", "xdot"], outputs=["F"], params=params,
                name=name)


def hysteretic_biviscous_sum(u, xdot, xddot, c_pra, c_prb, c_poa, c_pob,
                             vy, vd, f0):
    """The hysteretic bi-viscous force: the bi-viscous band shifted by
    vd sgn(xddot) along the velocity."""
    c_po = c_poa + c_pob * u
    shift = vd * np.sign(xddot)
    return (c_po * shift + biviscous_band(xdot - shift, c_pra + c_prb * u,
                                          c_po, vy) + f0)


def hysteretic_biviscous_force(params=None, name="force"):
    """Hysteretic bi-viscous model (Wereley, Pang and Kamath 1998).

    Their four parameters are the pre-yield and post-yield dampings c_pr,
    c_po, the yield force fy (the post-yield lines' intercept at xdot = 0)
    and the zero-force velocity intercept v0; the pre-yield line is
    c_pr (xdot - v0) while accelerating, c_pr (xdot + v0) while
    decelerating, so F-v has a loop. Written here with the band's
    half-width vy = fy / (c_pr - c_po) and its shift vd = c_pr v0 /
    (c_pr - c_po), in which F is linear in c_pr and c_po:

    Signals
    -------
    inputs : ``u`` filtered command, ``xdot`` (m/s), ``xddot`` (m/s^2)
    outputs : ``F`` (N)
    params : ``c_pra``, ``c_prb``, ``c_poa``, ``c_pob`` (N s/m, per unit
        of command), ``vy``, ``vd`` (m/s), ``f0`` (N)

    Equation
    --------
    s = sgn(xddot)
    F = c_po xdot - fy          xdot - s vd <= -vy
    F = c_pr (xdot - s v0)      |xdot - s vd| <= vy
    F = c_po xdot + fy          xdot - s vd >= vy
    with fy = (c_pr - c_po) vy, v0 = vd (c_pr - c_po) / c_pr, plus f0;
    c_pr, c_po affine in u.

    Discontinuities: F jumps where xddot changes sign (from one branch to
    the other) and kinks where xdot crosses +-vy +- vd.
    """
    block = Block("mrdamper.blocks.force_maps.hysteretic_biviscous_force",
                  ("F = c_po s vd + c_pr clip(xdot - s vd, -vy, vy) + c_po "
                   "(xdot - s vd - clip(xdot - s vd, -vy, vy)) + f0",
                   "s = sgn(xddot), c_pr = c_pra + c_prb u, c_po = c_poa + "
                   "c_pob u"),
                  output=hysteretic_biviscous_sum,
                  params=("c_pra", "c_prb", "c_poa", "c_pob", "vy", "vd",
                          "f0"),
                  vectorized=True,
                  crossings=lambda p: (Crossing("xddot", 0.0),) + tuple(
                      Crossing("xdot", a * p["vy"] + b * p["vd"])
                      for a in (1, -1) for b in (1, -1)))
    return leaf(block, inputs=["u", "xdot", "xddot"], outputs=["F"],
                params=params, name=name)


def polynomial_sum(u, xdot, xddot, p0b, p1a, p1b, p2a, p2b, p3a, p3b, p4a,
                   p4b, p5a, p5b, p6a, p6b, q0a, q0b, q1a, q1b, q2a, q2b,
                   q3a, q3b, q4a, q4b, q5a, q5b, q6a, q6b, f0):
    """The polynomial force (order 6, Horner's scheme)."""
    v = xdot
    mean = p0b * u + v * ((p1a + p1b * u) + v * ((p2a + p2b * u) + v * (
        (p3a + p3b * u) + v * ((p4a + p4b * u) + v * (
            (p5a + p5b * u) + v * (p6a + p6b * u))))))
    half = (q0a + q0b * u) + v * ((q1a + q1b * u) + v * ((q2a + q2b * u) + v * (
        (q3a + q3b * u) + v * ((q4a + q4b * u) + v * (
            (q5a + q5b * u) + v * (q6a + q6b * u))))))
    return f0 + mean + np.sign(xddot) * half


def polynomial_force(params=None, name="force"):
    """Polynomial model (Choi, Lee and Park 2001).

    One polynomial in the velocity for the loop's upper branch (positive
    acceleration) and one for its lower (negative acceleration), each
    coefficient linear in the command. Written as their mean a_i and half
    difference b_i, the constant term's offset being f0:

    Signals
    -------
    inputs : ``u`` filtered command, ``xdot`` (m/s), ``xddot`` (m/s^2)
    outputs : ``F`` (N)
    params : ``p0b``, ``p{i}a``, ``p{i}b`` (i = 1..6), ``q{i}a``,
        ``q{i}b`` (i = 0..6), N (s/m)^i per unit of command for the ``b``
        ones; ``f0`` (N)

    Equation
    --------
    F = f0 + sum_{i=0}^{6} (a_i(u) + sgn(xddot) b_i(u)) xdot^i
    a_0 = p0b u, a_i = p_ia + p_ib u, b_i = q_ia + q_ib u
    (Choi et al.'s upper and lower coefficients are a_i +- b_i)

    Discontinuity: F jumps where xddot changes sign.
    """
    if len(POLYNOMIAL_COEFFICIENTS) != 4 * POLYNOMIAL_ORDER + 3 \
            or POLYNOMIAL_ORDER != 6:
        raise ValueError("polynomial_sum is written for order 6")
    block = Block("mrdamper.blocks.force_maps.polynomial_force",
                  ("F = f0 + sum_{i=0}^{6} (a_i(u) + sgn(xddot) b_i(u)) "
                   "xdot^i",
                   "a_0 = p0b u, a_i = p_ia + p_ib u, b_i = q_ia + q_ib u"),
                  output=polynomial_sum,
                  params=POLYNOMIAL_COEFFICIENTS + ("f0",), vectorized=True,
                  crossings=lambda p: (Crossing("xddot", 0.0),))
    return leaf(block, inputs=["u", "xdot", "xddot"], outputs=["F"],
                params=params, name=name)


def tanh_sum(u, x, xdot, ca, cb, k, alpha_a, alpha_b, tanh_beta, tanh_delta,
             f0):
    """The hyperbolic tangent force."""
    return ((ca + cb * u) * xdot + k * x + (alpha_a + alpha_b * u) * np.tanh(
        tanh_beta * xdot + tanh_delta * np.sign(x)) + f0)


def tanh_force(params=None, name="force"):
    """Hyperbolic tangent model (Kwok, Ha, Nguyen, Li and Samali 2006).

    Signals
    -------
    inputs : ``u`` filtered command, ``x`` (m), ``xdot`` (m/s)
    outputs : ``F`` (N)
    params : ``ca``, ``cb`` (N s/m, per unit of command), ``k`` (N/m),
        ``alpha_a``, ``alpha_b`` (N, per unit of command), ``tanh_beta``
        (s/m), ``tanh_delta`` (-), ``f0`` (N)

    Equation
    --------
    F = c(u) xdot + k x + alpha(u) tanh(beta xdot + delta sgn(x)) + f0
    c = ca + cb u, alpha = alpha_a + alpha_b u

    Discontinuity: F jumps where x changes sign.
    """
    block = Block("mrdamper.blocks.force_maps.tanh_force",
                  ("F = (ca + cb u) xdot + k x + (alpha_a + alpha_b u) "
                   "tanh(tanh_beta xdot + tanh_delta sgn(x)) + f0",),
                  output=tanh_sum,
                  params=("ca", "cb", "k", "alpha_a", "alpha_b", "tanh_beta",
                          "tanh_delta", "f0"), vectorized=True,
                  crossings=lambda p: (Crossing("x", 0.0),))
    return leaf(block, inputs=["u", "x", "xdot"], outputs=["F"],
                params=params, name=name)
