"""Independent flat right-hand sides of both damper models, for the tests.

Written from the thesis's equations (Eqs 2.1-2.8, with the misprints read as
in the README) without importing ``blocks`` or ``diagrams``, and integrated
with SciPy's DOP853 at tight tolerances, restarting at every velocity
reversal.
"""

import numpy as np
from scipy.integrate import solve_ivp

# Table 3.1 retyped here, on purpose not imported from the project.
BW = dict(alpha_a=26.0, alpha_b=29.1, c0a=105.4, c0b=131.6, k0a=0.0014,
          k0b=0.001, x0=0.0, gamma=141.0, beta=141.0, A=2074.5, n=2.0,
          eta=100.0)
MBW = dict(alpha_a=46.2, alpha_b=41.2, c0a=110.0, c0b=114.3, c1a=8359.2,
           c1b=7482.9, k0=0.002, k1=0.0097, x0=0.0, gamma=164.0, beta=164.0,
           A=1107.2, n=2.0, eta=100.0)


def sine(X, w):
    """The motion x = X sin(w t): t -> (x, v)."""
    return lambda t: (X * np.sin(w * t), X * w * np.cos(w * t))


def _value(current, t):
    """A constant current, or a function of time."""
    return current(t) if callable(current) else current


def zdot(p, v, z):
    return (-p["gamma"] * abs(v) * z * abs(z) ** (p["n"] - 1)
            - p["beta"] * v * abs(z) ** p["n"] + p["A"] * v)


def bw_rhs(t, s, p, current, motion):
    u, z = s
    v = motion(t)[1]
    return [-p["eta"] * (u - _value(current, t)), zdot(p, v, z)]


def bw_force(t, s, p, motion):
    u, z = s
    x, v = motion(t)
    return ((p["alpha_a"] + p["alpha_b"] * u) * z
            + (p["c0a"] + p["c0b"] * u) * v
            + (p["k0a"] + p["k0b"] * u) * (x - p["x0"]))


def mbw_ydot(t, s, p, motion):
    u, z, y = s
    x, v = motion(t)
    alpha = p["alpha_a"] + p["alpha_b"] * u
    c0 = p["c0a"] + p["c0b"] * u
    c1 = p["c1a"] + p["c1b"] * u
    return (alpha * z + c0 * v + p["k0"] * (x - y)) / (c0 + c1)


def mbw_rhs(t, s, p, current, motion):
    u, z, y = s
    v = motion(t)[1]
    yd = mbw_ydot(t, s, p, motion)
    return [-p["eta"] * (u - _value(current, t)), zdot(p, v - yd, z), yd]


def mbw_force(t, s, p, motion):
    u, z, y = s
    x = motion(t)[0]
    c1 = p["c1a"] + p["c1b"] * u
    return c1 * mbw_ydot(t, s, p, motion) + p["k1"] * (x - p["x0"])


MODELS = {"bw": (BW, bw_rhs, bw_force, 2), "mbw": (MBW, mbw_rhs, mbw_force, 3)}


def flat_force(model, current, X, w, times, params=None, rtol=1e-12,
               atol=1e-12):
    """Force of ``model`` at ``times`` from rest, by the flat equations,
    with Table 3.1's column overridden by ``params``."""
    reversals = (np.pi / 2 + np.pi * np.arange(0, int(times[-1] * w / np.pi) + 2)) / w
    return flat_driven_force(model, times, sine(X, w), current, reversals,
                             params, rtol=rtol, atol=atol)


def flat_driven_force(model, times, motion, current, cuts, params=None,
                      rtol=1e-12, atol=1e-12, method="DOP853"):
    """Force of ``model`` at ``times`` from rest under any ``motion``
    (t -> (x, v)) and ``current`` (a number or a function of t), the
    integration restarted at each of ``cuts`` (the velocity reversals and
    the current's kinks), with Table 3.1's column overridden by
    ``params``."""
    p, rhs, force, nstates = MODELS[model]
    p = {**p, **(params or {})}
    cuts = np.asarray(cuts, dtype=float)
    bounds = np.concatenate([[times[0]],
                             np.sort(cuts[(cuts > times[0])
                                          & (cuts < times[-1])]),
                             [times[-1]]])
    state = np.zeros(nstates)
    F = np.empty_like(times)
    for a, b in zip(bounds[:-1], bounds[1:]):
        mask = (times >= a) & (times <= b)
        sol = solve_ivp(rhs, (a, b), state, method=method, rtol=rtol,
                        atol=atol, dense_output=True,
                        args=(p, current, motion))
        state = sol.y[:, -1]
        F[mask] = [force(t, sol.sol(t), p, motion) for t in times[mask]]
    return F


# Closed loop of Fig 3.21 around the Bouc-Wen damper, written flat.

def flat_wave(waveform, theta):
    """Unit waveforms written out (not scipy.signal): period 2 pi."""
    phase = np.mod(theta, 2 * np.pi)
    if waveform == "sine":
        return np.sin(theta)
    if waveform == "square":
        return 1.0 if phase < np.pi else -1.0
    return phase / np.pi - 1.0       # sawtooth rising from -1 to 1


PHASES = {"sine": np.pi / 2, "square": np.pi / 2, "sawtooth": 3 * np.pi / 2}


def flat_current(Fc, F, B, G, i_min, i_max):
    command = B * (Fc - G * F) * np.sign(F)
    return min(max(command, i_min), i_max)


def flat_tracking(waveform, B, G, times, amplitude=950.0, i_min=0.0,
                  i_max=5.0, period=2 * np.pi, params=None, rtol=1e-12,
                  atol=1e-12, X=1.0, w=1.0):
    """Fc, F and i of the Bouc-Wen force-tracking loop under x = X sin(w t)
    m, the integration restarted at every velocity reversal and at every
    jump of the desired force (theta = 2 pi t / period + phase crossing a
    multiple of pi for the square wave, of 2 pi for the sawtooth)."""
    p = {**BW, **(params or {})}
    phase = PHASES[waveform]
    motion = sine(X, w)

    def desired(t):
        return amplitude * flat_wave(waveform, 2 * np.pi * t / period + phase)

    def current(t, s):
        return flat_current(desired(t), bw_force(t, s, p, motion),
                            B, G, i_min, i_max)

    def rhs(t, s):
        u, z = s
        return [-p["eta"] * (u - current(t, s)), zdot(p, motion(t)[1], z)]

    end = times[-1]
    cuts = list((np.pi / 2 + np.pi * np.arange(0, int(end * w / np.pi) + 2))
                / w)
    jump = {"sine": None, "square": np.pi, "sawtooth": 2 * np.pi}[waveform]
    if jump:
        k = np.arange(-2, int(2 * np.pi * end / period / jump) + 3)
        cuts += list((k * jump - phase) * period / (2 * np.pi))
    cuts = sorted(c for c in cuts if 0 < c < end)
    bounds = [times[0]]
    for c in cuts:
        if c - bounds[-1] > 1e-9:
            bounds.append(c)
    bounds.append(end)
    state = np.zeros(2)
    out = np.empty((3, len(times)))
    for a, b in zip(bounds[:-1], bounds[1:]):
        mask = (times >= a) & (times <= b)
        # evaluate the desired force inside the segment, never on its edge
        sol = solve_ivp(lambda t, s: rhs(min(max(t, a + 1e-12), b - 1e-12), s),
                        (a, b), state, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True)
        state = sol.y[:, -1]
        for k in np.flatnonzero(mask):
            t = times[k]
            s = sol.sol(t)
            out[:, k] = (desired(t), bw_force(t, s, p, motion),
                         current(t, s))
    return out


def flat_force_located(model, times, motion, current, steps, params=None,
                       rtol=1e-13, atol=1e-13):
    """Force of ``model`` at ``times`` from rest under any ``motion``
    (t -> (x, v)) and a current that is a function of t stepping at
    ``steps``: the integration restarted at each step and at each sign
    change of the velocity, found by ``solve_ivp``'s own event location
    (a terminal event on v, watching the direction opposite to the last
    crossing after each restart). DOP853 at 1e-12 is 7e-6 N off after a
    few reversals of a 4.5 s multi-sine run; 1e-13 and 1e-14 agree to
    2e-8 N."""
    p, rhs, force, nstates = MODELS[model]
    p = {**p, **(params or {})}
    steps = sorted(s for s in steps if times[0] < s < times[-1])
    bounds = [times[0]] + steps + [times[-1]]
    state, F, direction = np.zeros(nstates), np.empty_like(times), 0.0
    reversals = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        t0 = a
        while b - t0 > 1e-12:
            def velocity(t, s, *args):
                return motion(t)[1]
            velocity.terminal, velocity.direction = True, direction
            sol = solve_ivp(rhs, (t0, b), state, method="DOP853", rtol=rtol,
                            atol=atol, dense_output=True, events=velocity,
                            args=(p, current, motion))
            end = sol.t[-1]
            mask = (times >= t0) & (times <= end)
            F[mask] = [force(t, sol.sol(t), p, motion) for t in times[mask]]
            state = sol.y[:, -1]
            if sol.status != 1:
                break
            reversals.append(end)
            before = motion(0.5 * (t0 + end))[1]
            direction = -1.0 if before < 0 else 1.0
            t0 = end
    return F, np.array(reversals)
