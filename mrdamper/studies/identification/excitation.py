"""The design of an identification excitation."""

import numpy as np


def rich_excitation(duration=10.0, rate=1000, seed=0,
                    amplitudes_m=(0.02, 0.008, 0.003),
                    frequencies_hz=(0.4, 1.3, 2.9),
                    levels_A=(0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0,
                              4.5, 5.0), hold_s=0.5):
    """An identification excitation: a sum of sines in x (several
    amplitudes and frequencies, so the trace has large and small strokes,
    fast and slow reversals) and a commanded current stepped through
    shuffled levels.

    Parameters
    ----------
    duration : float
        Seconds.
    rate : int
        Samples per second.
    seed : int
        Seeds the phases of the sines and the order of the levels.
    amplitudes_m, frequencies_hz : sequence of float
        x = sum_k X_k sin(2 pi f_k t + phi_k) (m).
    levels_A : sequence of float
        Current levels, each held ``hold_s`` seconds, in a shuffled order
        (repeated as needed).

    Returns
    -------
    dict
        ``t``, ``x``, ``xdot`` (exact derivative of x) and ``i``, sampled.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(duration * rate)) + 1) / rate
    omega = 2 * np.pi * np.asarray(frequencies_hz, dtype=float)[:, None]
    amplitude = np.asarray(amplitudes_m, dtype=float)[:, None]
    phase = rng.uniform(0, 2 * np.pi, size=(len(omega), 1))
    x = np.sum(amplitude * np.sin(omega * t + phase), axis=0)
    xdot = np.sum(amplitude * omega * np.cos(omega * t + phase), axis=0)
    blocks = int(np.ceil(duration / hold_s)) + 1
    order = np.concatenate([rng.permutation(levels_A)
                            for _ in range(blocks // len(levels_A) + 1)])
    i = order[np.minimum((t / hold_s).astype(int), len(order) - 1)]
    return {"t": t, "x": x, "xdot": xdot, "i": i}


