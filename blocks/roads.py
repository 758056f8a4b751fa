"""Road sources for the quarter car (issue 13): the road's height under
the tyre and its rate, as functions of time, for a random road (a periodic
quintic spline through its samples), a haversine bump and a logarithmic
sine sweep. Sources as :mod:`mrdamper.blocks.sources` describes them."""

import numpy as np

from mrdamper.blocks import Block, leaf


class PeriodicQuintic:
    """The periodic quintic spline through ``values`` at k period / M."""

    def __init__(self, period, values):
        import array
        from scipy.interpolate import PPoly, make_interp_spline
        self.period, self.count = float(period), len(values)
        self.step = self.period / self.count
        spline = PPoly.from_spline(make_interp_spline(
            np.arange(self.count + 1) * self.step,
            np.append(values, values[0]), k=5, bc_type="periodic"))
        first = int(np.searchsorted(spline.x, 0.0))
        self.c = np.ascontiguousarray(spline.c[:, first:first + self.count])
        self.rows = [array.array("d", r.tobytes()) for r in self.c]


def periodic_quintic(t, s):
    """The spline of a :class:`PeriodicQuintic` at ``t``, and its slope."""
    tm = t % s.period
    k = min(int(tm / s.step), s.count - 1)
    d = tm - k * s.step
    r5, r4, r3, r2, r1, r0 = s.rows
    c5, c4, c3, c2, c1 = r5[k], r4[k], r3[k], r2[k], r1[k]
    return ((((c5 * d + c4) * d + c3) * d + c2) * d + c1) * d + r0[k], (
        (((5 * c5 * d + 4 * c4) * d + 3 * c3) * d + 2 * c2) * d + c1)


def periodic_quintic_many(t, s):
    """:func:`periodic_quintic` at many times (the same arithmetic)."""
    tm = np.mod(t, s.period)
    k = np.minimum((tm / s.step).astype(np.int64), s.count - 1)
    d = tm - k * s.step
    c5, c4, c3, c2, c1, c0 = s.c[:, k]
    return np.array([((((c5 * d + c4) * d + c3) * d + c2) * d + c1) * d + c0,
                     (((5 * c5 * d + 4 * c4) * d + 3 * c3) * d + 2 * c2) * d
                     + c1])


def periodic_signal(period, values, signal="zr", name="road"):
    """Outputs ``signal`` s(t), the periodic quintic spline through values[k]
    at k period / M, and ``signal_dot``, its own slope: C4, no time events."""
    block = Block("mrdamper.blocks.roads.periodic_signal",
                  (f"{signal}(t) = periodic quintic spline through samples",
                   f"{signal}_dot(t) = d{signal}/dt of that spline"),
                  output=periodic_quintic, array_output=periodic_quintic_many,
                  constants=(PeriodicQuintic(period, values),), time=True,
                  vectorized=True)
    return leaf(block, inputs=[], outputs=[signal, signal + "_dot"], name=name)


def haversine(t, height, length, start, speed):
    """zr = height/2 (1 - cos(2 pi s)), s = (speed t - start) / length in
    [0, 1], and zr_dot."""
    s = np.minimum(np.maximum((speed * t - start) / length, 0.0), 1.0)
    return (0.5 * height * (1.0 - np.cos(2 * np.pi * s)),
            np.pi * height * speed / length * np.sin(2 * np.pi * s))


def haversine_bump(params=None, name="road"):
    """A haversine bump at constant speed: outputs ``zr`` (m), ``zr_dot``
    (m/s), params ``height``, ``length``, ``start`` (m), ``speed`` (m/s), as
    :func:`haversine`; zr'' jumps at the bump's ends, its time events."""
    def time_events(p, duration):
        times = np.array([p["start"], p["start"] + p["length"]]) / p["speed"]
        return times[(times > 0) & (times < duration)]
    block = Block("mrdamper.blocks.roads.haversine_bump",
                  ("zr = height/2 (1 - cos(2 pi (speed t - start) / length))",
                   "zr_dot = pi height speed / length sin(...), on the bump"),
                  output=haversine, params=("height", "length", "start",
                                            "speed"), time=True,
                  vectorized=True, time_events=time_events)
    return leaf(block, inputs=[], outputs=["zr", "zr_dot"], params=params,
                name=name)


def log_chirp(t, amplitude, f_start, f_stop, duration):
    """zr = amplitude sin(phi), phi = 2 pi f_start (e^(a t) - 1) / a, a =
    ln(f_stop / f_start) / duration; zr_dot = amplitude cos(phi) phi'."""
    rate = np.log(f_stop / f_start) / duration    # the a of e^(a t)
    grow = np.exp(rate * t)
    phi = 2 * np.pi * f_start * (grow - 1.0) / rate
    return (amplitude * np.sin(phi),
            amplitude * np.cos(phi) * 2 * np.pi * f_start * grow)


def sine_sweep(params=None, name="road"):
    """A log sine sweep of zr (a shaker rig), outputs ``zr``, ``zr_dot``:
    :func:`log_chirp` of amplitude (m), f_start, f_stop (Hz), duration (s)."""
    block = Block("mrdamper.blocks.roads.sine_sweep",
                  ("zr = amplitude sin(phi), phi' = 2 pi f_start "
                   "(f_stop / f_start)^(t / duration)",
                   "zr_dot = amplitude cos(phi) phi'"),
                  output=log_chirp, params=("amplitude", "f_start", "f_stop",
                                            "duration"), time=True,
                  vectorized=True)
    return leaf(block, inputs=[], outputs=["zr", "zr_dot"], params=params,
                name=name)
