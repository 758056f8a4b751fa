"""The force maps of the models the thesis's Chapter 2 review names
(:mod:`mrdamper.blocks.force_maps`), each against its paper's equation written
here in numpy as the paper states it (piecewise where the paper is), at
many points, on the one-time path, the many-times path and compiled by
numba; and their diagrams (:mod:`mrdamper.diagrams.reviewed`) against the
filter
of Eq 2.4 solved in closed form."""

import numpy as np
import pytest

from mrdamper.blocks import block_of
from mrdamper.blocks.force_maps import (bingham_force, biviscous_force,
                                        hysteretic_biviscous_force,
                                        polynomial_force, tanh_force)
from mrdamper.diagrams.reviewed import FORCE_MAPS, reviewed_damper
from mrdamper.constants.zoo import DEFAULTS
from mrdamper.models.polynomial import COEFFICIENTS as POLYNOMIAL_COEFFICIENTS
from mrdamper.engine.codegen import kernel
from mrdamper.engine.simulation import Scenario, simulate

RNG = np.random.default_rng(3)
N = 400
U = RNG.uniform(0.0, 2.25, N)
X = RNG.uniform(-0.02, 0.02, N)
V = RNG.uniform(-0.3, 0.3, N)
A = RNG.normal(0.0, 5.0, N)


def paper_bingham(u, v, p):
    """Stanway et al. 1987: F = fc sgn(v) + c0 v + f0."""
    fc = p["fca"] + p["fcb"] * u
    c0 = p["c0a"] + p["c0b"] * u
    return fc * np.sign(v) + c0 * v + p["f0"]


def paper_biviscous(u, v, p):
    """Stanway et al. 1996: c_pr v while |c_pr v| <= fy, else
    c_po v + fy (1 - c_po / c_pr) sgn(v)."""
    c_pr = p["c_pra"] + p["c_prb"] * u
    c_po = p["c_poa"] + p["c_pob"] * u
    fy = c_pr * p["vy"]
    pre = c_pr * v
    post = c_po * v + fy * (1 - c_po / c_pr) * np.sign(v)
    return np.where(np.abs(pre) <= fy, pre, post) + p["f0"]


def paper_hysteretic(u, v, a, p):
    """Wereley, Pang and Kamath 1998, their four parameters c_pr, c_po,
    fy, v0 and the breakpoints v1, v2 of each branch."""
    c_pr = p["c_pra"] + p["c_prb"] * u
    c_po = p["c_poa"] + p["c_pob"] * u
    fy = (c_pr - c_po) * p["vy"]
    v0 = p["vd"] * (c_pr - c_po) / c_pr
    v1 = (fy - c_pr * v0) / (c_pr - c_po)
    v2 = (fy + c_pr * v0) / (c_pr - c_po)
    out = np.empty_like(v)
    for k in range(len(v)):
        if a[k] > 0:
            lo, hi, mid = -v1[k], v2[k], c_pr[k] * (v[k] - v0[k])
        else:
            lo, hi, mid = -v2[k], v1[k], c_pr[k] * (v[k] + v0[k])
        if v[k] <= lo:
            out[k] = c_po[k] * v[k] - fy[k]
        elif v[k] >= hi:
            out[k] = c_po[k] * v[k] + fy[k]
        else:
            out[k] = mid
    return out + p["f0"]


def paper_polynomial(u, v, a, p):
    """Choi, Lee and Park 2001: F = sum a_i v^i with the upper loop's
    coefficients for positive acceleration, the lower's for negative, each
    linear in the command (upper = mean + half difference)."""
    out = np.full_like(v, p["f0"])
    for i in range(7):
        mean = (p["p0b"] * u if i == 0 else p[f"p{i}a"] + p[f"p{i}b"] * u)
        half = p[f"q{i}a"] + p[f"q{i}b"] * u
        upper, lower = mean + half, mean - half
        out += np.where(a > 0, upper, lower) * v ** i
    return out


def paper_tanh(u, x, v, p):
    """Kwok et al. 2006."""
    return ((p["ca"] + p["cb"] * u) * v + p["k"] * x
            + (p["alpha_a"] + p["alpha_b"] * u)
            * np.tanh(p["tanh_beta"] * v + p["tanh_delta"] * np.sign(x))
            + p["f0"])


def paper_dahl(u, v, t, p):
    """Ikhouane and Dyke 2007, from rest at a constant velocity v > 0:
    w' = rho v (1 - w), so w = 1 - exp(-rho v t)."""
    w = 1.0 - np.exp(-p["rho"] * v * t)
    return ((p["kx_a"] + p["kx_b"] * u) * v + (p["kw_a"] + p["kw_b"] * u) * w
            + p["f0"])


def paper_lugre(u, v, t, p):
    """Jiménez and Álvarez-Icaza 2005 as reviews quote it, from rest at a
    constant velocity v > 0: z' = v - rho v z, so z = (1 - exp(-rho v
    t)) / rho."""
    z = (1.0 - np.exp(-p["rho"] * v * t)) / p["rho"]
    zdot = v - p["rho"] * v * z
    return ((p["kz_a"] + p["kz_b"] * u) * z + p["sigma_1"] * zdot
            + (p["c_a"] + p["c_b"] * u) * v + p["f0"])


def random_params(model):
    """A parameter set away from the defaults (every coefficient
    nonzero)."""
    rng = np.random.default_rng(len(model))
    p = {k: float(v) * rng.uniform(0.5, 2.0) for k, v in
         DEFAULTS[model].items()}
    p["f0"] = -87.0
    if model == "polynomial":
        p.update({name: float(rng.normal(0.0, 50.0) * 5.0 ** int(name[1]))
                  for name in POLYNOMIAL_COEFFICIENTS})
    if model == "hysteretic_biviscous":
        p["vd"] = 0.3 * p["vy"]
    return p


CASES = {
    "bingham": (bingham_force, lambda p: paper_bingham(U, V, p),
                lambda: [U, V]),
    "biviscous": (biviscous_force, lambda p: paper_biviscous(U, V, p),
                  lambda: [U, V]),
    "hysteretic_biviscous": (hysteretic_biviscous_force,
                             lambda p: paper_hysteretic(U, V, A, p),
                             lambda: [U, V, A]),
    "polynomial": (polynomial_force, lambda p: paper_polynomial(U, V, A, p),
                   lambda: [U, V, A]),
    "tanh": (tanh_force, lambda p: paper_tanh(U, X, V, p),
             lambda: [U, X, V]),
}


@pytest.mark.parametrize("model", list(CASES))
def test_force_map_is_its_papers_equation(model):
    build, paper, inputs = CASES[model]
    p = random_params(model)
    system = build(p)
    block = block_of(system)
    expected = paper(p)
    u = np.array(inputs())
    many = block.outputs_at(system, np.zeros(N), np.zeros((0, N)), u, p)[0]
    np.testing.assert_allclose(many, expected, rtol=1e-12,
                               atol=1e-9 * np.abs(expected).max())
    one = np.array([system.output(0.0, np.zeros(0), u[:, k], p)[0]
                    for k in range(N)])
    np.testing.assert_allclose(one, expected, rtol=1e-12,
                               atol=1e-9 * np.abs(expected).max())
    compiled = kernel(block.output)      # as the compiled backend compiles it
    args = [p[name] for name in block.params]
    nb = np.array([compiled(*u[:, k], *args) for k in range(N)])
    np.testing.assert_allclose(nb, expected, rtol=1e-12,
                               atol=1e-9 * np.abs(expected).max())


def test_the_hysteretic_model_has_a_loop_and_the_others_none():
    """Same velocity, opposite accelerations: only the models that switch
    on the acceleration differ, by 2 c_pr v0 in the pre-yield band."""
    p = random_params("hysteretic_biviscous")
    v = np.zeros(3)
    plus = paper_hysteretic(np.zeros(3), v, np.ones(3), p)
    minus = paper_hysteretic(np.zeros(3), v, -np.ones(3), p)
    v0 = p["vd"] * (p["c_pra"] - p["c_poa"]) / p["c_pra"]
    assert minus - plus == pytest.approx(2 * p["c_pra"] * v0)
    system = hysteretic_biviscous_force(p)
    got = [system.output(0.0, np.zeros(0), np.array([0.0, 0.0, s]), p)[0]
           for s in (1.0, -1.0)]
    assert got[1] - got[0] == pytest.approx(2 * p["c_pra"] * v0)


@pytest.mark.parametrize("model, signals", [
    ("bingham", {"xdot"}), ("biviscous", {"xdot"}),
    ("hysteretic_biviscous", {"xdot", "xddot"}),
    ("polynomial", {"xddot"}), ("tanh", {"x"})])
def test_force_maps_declare_their_discontinuities(model, signals):
    build = CASES[model][0]
    p = random_params(model)
    crossings = block_of(build(p)).crossings(p)
    assert {c.signal for c in crossings} == signals
    if model == "biviscous":
        assert sorted(c.level for c in crossings) == [-p["vy"], p["vy"]]


@pytest.mark.parametrize("model", list(FORCE_MAPS))
def test_diagram_filters_the_command_as_eq_2_4(model):
    """A step of the command from 0 to 1 at t = 0, at rest, under a
    constant motion: u = 1 - exp(-eta t), and the force is the map's at
    that u (every model's own equation, independent here)."""
    p = random_params(model)
    damper = reviewed_damper(model, p, outputs="all")
    motion = {"x": 0.01, "xdot": 0.05, "xddot": 1.0}
    inputs = {"i": 1.0, **{k: v for k, v in motion.items()
                           if k in damper.input_labels}}
    response = simulate(damper, Scenario(f"{model}/step", duration=0.05,
                                         samples_per_second=2000,
                                         inputs=inputs, params=p,
                                         backend="python"))
    t = response.time
    u = 1.0 - np.exp(-p["eta"] * t)
    np.testing.assert_allclose(response.outputs["u"], u, atol=1e-7)
    n = len(t)
    v, x, a = (np.full(n, motion[k]) for k in ("xdot", "x", "xddot"))
    expected = {"bingham": lambda: paper_bingham(u, v, p),
                "biviscous": lambda: paper_biviscous(u, v, p),
                "hysteretic_biviscous": lambda: paper_hysteretic(u, v, a, p),
                "polynomial": lambda: paper_polynomial(u, v, a, p),
                "tanh": lambda: paper_tanh(u, x, v, p),
                "dahl": lambda: paper_dahl(u, v, t, p),
                "lugre": lambda: paper_lugre(u, v, t, p)}[model]()
    np.testing.assert_allclose(response.outputs["F"], expected, rtol=1e-6,
                               atol=1e-6 * np.abs(expected).max())
