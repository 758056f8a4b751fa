"""A switch that cannot hang (issue #33, item 3): a hard switch that slides
is stopped as chattering at once, with one line naming it, on both
backends; a switching hysteresis or a minimum dwell time goes through it,
and the run is the one the latched controller gives, computed here by
hand.

The analytic case: a relay around an integrator, x' = u + c with
u = -1 while the latch is on (the engine keeps it on while x > 0) and
+1 while it is off, |c| < 1. Both sides drive x towards 0, where the exact
switch slides. Piecewise linear, so the switches of the latched relay
(band or dwell) are computed exactly by :func:`latched_relay`.
"""

import re

import numpy as np
import pytest
import control as ct

from mrdamper.blocks import Block, Crossing, leaf
from mrdamper.engine.restarts import (CHATTER_RULES, Chattering, Switching,
                                      Watched)
from mrdamper.engine.simulation import Scenario, simulate

#: The plant's drift c, the start x0, the run's length T.
C, X0, T = 0.25, 0.1, 0.5

BACKENDS = ("python", "compiled")


def relay_rate(on, x):
    return 0.0


def relay_output(on, x):
    return (-1.0 if on > 0.5 else 1.0), x


def plant_rate(x, u, c):
    return u + c


def relay_loop():
    """x' = u + c, u = -1 if on else +1, the latch ``on`` over x through
    0."""
    relay = leaf(Block("tests.test_chattering.relay",
                       ("u = -1 if on else 1",), update=relay_rate,
                       output=relay_output,
                       crossings=lambda p: (Crossing("s", 0.0, latch="on"),)),
                 inputs=["x"], outputs=["u", "s"], states=["on"],
                 name="relay")
    plant = leaf(Block("tests.test_chattering.plant", ("x' = u + c",),
                       update=plant_rate, params=("c",)),
                 inputs=["u"], outputs=["x"], states=["x"], params={"c": C},
                 name="plant")
    return ct.interconnect([relay, plant], inplist=[], inputs=[],
                           outlist=["plant.x", "relay.u"], outputs=["x", "u"],
                           name="sliding")


def latched_relay(band, dwell, x0=X0, c=C, duration=T):
    """The latched relay by hand: the switch times, the crossings of 0
    not switched on at once, and x at any time (a function).

    On, x falls at 1 - c; off, it rises at 1 + c. The latch turns off
    where x falls through -band, on where it rises through +band; after a
    switch it holds for ``dwell``, and at the dwell's end takes the side
    x is then on (beyond the band)."""
    t, x, on = 0.0, x0, x0 > 0
    knots, switches, held = [(0.0, x0)], [], 0
    until = 0.0
    while t < duration:
        rate = (c - 1.0) if on else (c + 1.0)
        if t < until:                       # dwelling: to the dwell's end
            end = min(until, duration)
            # a crossing of 0 on the way is held
            if rate * x < 0 and abs(x / rate) < end - t:
                held += 1
            t, x = end, x + rate * (end - t)
            knots.append((t, x))
            if t >= duration:
                break
            if (x < -band) if on else (x > band):
                on = not on
                switches.append(t)
                until = t + dwell
            continue
        target = -band if on else band
        hit = t + (target - x) / rate
        # crossing 0 before the band's edge, without switching: held
        if band > 0 and (x > 0) == on and x != 0 and t + (0 - x) / rate < min(
                hit, duration):
            held += 1
        if hit >= duration:
            t, x = duration, x + rate * (duration - t)
            knots.append((t, x))
            break
        t, x = hit, target
        knots.append((t, x))
        on = not on
        switches.append(t)
        until = t + dwell
        if dwell and band == 0:
            # the switch at 0 is followed at once by the crossing back,
            # which the dwell holds
            held += 1
    times, values = zip(*knots)
    return np.array(switches), held, lambda s: np.interp(s, times, values)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_sliding_switch_stops_at_once_naming_it(backend):
    """The exact switch slides at x = 0 from t = x0 / (1 - c): the run
    stops there, after the first rule's count of crossings, not later,
    with one line naming the crossing, the time, the rate and how to go
    on."""
    count, window = CHATTER_RULES[0]
    crossed = []
    original = Watched.crossed

    def recording(self, j, t, before=None):
        crossed.append(t)
        return original(self, j, t, before)

    Watched.crossed = recording
    try:
        with pytest.raises(Chattering) as caught:
            simulate(relay_loop(), Scenario("relay", duration=T),
                     initial_state=[0.0, X0], backend=backend)
    finally:
        Watched.crossed = original
    err = caught.value
    message = str(err)
    assert "\n" not in message
    assert err.crossing == "relay.s through 0"
    assert f"{count} crossings of relay.s through 0 in " in message
    assert "--switch-band" in message and "--switch-dwell" in message
    slides_at = X0 / (1 - C)
    assert err.time == pytest.approx(slides_at, abs=1e-9)
    assert err.count == count and err.span < window
    # stopped at the first chance: exactly the rule's count of crossings
    assert len(crossed) == count


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_band_goes_through_as_the_latched_relay(backend):
    band = 0.012
    switches, held, x_at = latched_relay(band, 0.0)
    response = simulate(relay_loop(), Scenario(
        "relay", duration=T, switching=Switching(band=band)),
        initial_state=[0.0, X0], backend=backend)
    x = response.outputs[0]
    assert np.max(np.abs(x - x_at(response.time))) < 1e-9
    # the count again from the cycle: the first switch at -band, then
    # rises of 2 band / (1 + c) and falls of 2 band / (1 - c)
    rise, fall = 2 * band / (1 + C), 2 * band / (1 - C)
    first = (X0 + band) / (1 - C)
    cycles, rest = divmod(T - first, rise + fall)
    assert len(switches) == 1 + 2 * int(cycles) + (rest > rise)
    assert response.notes == [
        f"relay.s through 0: {len(switches)} switches under hysteresis band "
        f"{band:g}; {held} crossings of the level held (not switched on at "
        f"once)"]
    # the relay's output flips at each switch: u at the output times
    u = response.outputs[1]
    expected = np.where(np.searchsorted(switches, response.time,
                                        side="right") % 2 == 0, -1.0, 1.0)
    away = np.min(np.abs(response.time[:, None] - switches[None, :]),
                  axis=1) > 1e-9
    assert np.array_equal(u[away], expected[away])


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_dwell_goes_through_as_the_latched_relay(backend):
    dwell = 0.01
    switches, held, x_at = latched_relay(0.0, dwell)
    response = simulate(relay_loop(), Scenario(
        "relay", duration=T, switching=Switching(dwell=dwell)),
        initial_state=[0.0, X0], backend=backend)
    assert np.max(np.abs(response.outputs[0] - x_at(response.time))) < 1e-9
    # by hand: off at t1 + n P, on at t1 + dwell + n P, with t1 = x0 /
    # (1 - c) and P = dwell + (1 + c) dwell - (1 - c) dwell ... as computed
    t1 = X0 / (1 - C)
    rise = (1 + C) * dwell                      # x at the dwell's end
    fall = (1 - C) * dwell
    period = 2 * dwell + (rise - fall) / (1 - C)
    offs = int(np.ceil((T - t1) / period))
    ons = int(np.ceil((T - t1 - dwell) / period))
    assert len(switches) == offs + ons
    assert held == offs
    assert response.notes == [
        f"relay.s through 0: {offs + ons} switches under dwell 10 ms; "
        f"{offs} crossings of the level held (not switched on at once)"]


def test_an_option_with_no_latched_switch_is_refused():
    from mrdamper.engine.runs import MODELS
    with pytest.raises(ValueError, match="no block of .* declares one"):
        simulate(MODELS["bw"](), Scenario("bw", duration=0.01,
                                          switching=Switching(dwell=1e-3)),
                 backend="python")


def test_switching_values_are_checked():
    for bad in (-1.0, np.inf, np.nan):
        with pytest.raises(ValueError, match="finite number >= 0"):
            Switching(band=bad)
    assert not Switching().active and Switching(dwell=1e-3).active


def test_a_run_reports_its_progress_as_it_goes():
    """The progress callback is given the simulated time after every solve
    (here every restart of a band's switch), rising to the duration."""
    reached = []
    simulate(relay_loop(), Scenario("relay", duration=T,
                                    switching=Switching(band=0.012)),
             initial_state=[0.0, X0], backend="python",
             progress=reached.append)
    switches, _, _ = latched_relay(0.012, 0.0)
    assert np.all(np.diff(reached) >= 0) and reached[-1] == T
    assert len(reached) >= len(switches) + 1


def test_dykes_step_in_the_quarter_car_stops_and_a_dwell_goes_through():
    """The user's case (issue #33): Dyke's clipped-optimal step around the
    Bouc-Wen damper in the quarter car slides once the bump starts
    (0.5 s); the run stops there, before the bump ends, naming the
    law's switch; with a dwell of 1 ms (Dyke's 1 kHz) it finishes, no two
    switches closer than the dwell."""
    from mrdamper.studies.roads import Road
    from mrdamper.studies.suspension import Ride, run_ride
    road = Road(kind="bump", speed=20.0, duration=0.8)
    ride = Ride(road, controller="clipped-optimal",
                gains={"force_band": 0.0}, backend="python")
    with pytest.raises(Chattering) as caught:
        run_ride(ride)
    assert caught.value.crossing == "clipped_optimal.s through 0"
    assert 0.5 < caught.value.time < 0.6
    switched = []
    originals = Watched.switch, Watched.begin

    def recorded(method):
        # the times the latch turns: at a located crossing (switch) or at
        # a dwell's end (begin)
        def wrapper(self, t, state):
            before = sum(self.switches)
            result = method(self, t, state)
            switched.extend([t] * (sum(self.switches) - before))
            return result
        return wrapper

    Watched.switch, Watched.begin = (recorded(m) for m in originals)
    try:
        response = run_ride(ride.with_(switching=Switching(dwell=1e-3)))
    finally:
        Watched.switch, Watched.begin = originals
    assert response.time[-1] == pytest.approx(0.8)
    assert len(switched) > 10
    assert np.min(np.diff(switched)) >= 1e-3 - 1e-9
    assert response.notes == [
        f"clipped_optimal.s through 0: {len(switched)} switches under "
        f"dwell 1 ms; " + response.notes[0].split("; ")[1]]


def test_ride_refuses_a_switching_option_without_a_latched_switch(capsys):
    from mrdamper.cli import main
    assert main(["ride", "--controller", "skyhook", "--road", "bump",
                 "--switch-dwell", "0.001"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--switch-dwell" in err[0] \
        and "--force-band 0" in err[0]
    assert main(["ride", "--controller", "skyhook", "--force-band", "0"]) == 2


def test_a_switch_no_block_declares_stops_where_it_starts_to_slide():
    """A user's relay with no declared crossing, x' = -sign(x) + 1/2 from
    x(0) = 0.1: x reaches 0 at t = 0.1 / (1 - 1/2) = 0.2 s and slides
    there, in steps of a few ulp. The compiled integrator stops within
    a millisecond of it (SLIDE_STEPS steps over less than SLIDE_SPAN_S),
    in one message saying what to do, instead of running without end."""
    import mrdamper
    from mrdamper.engine import integrator
    from mrdamper.engine.restarts import SimulationError
    relay = ct.nlsys(lambda t, x, u, p: [-np.sign(x[0]) + 0.5], None,
                     inputs=[], outputs=["x"], states=["x"], name="relay")
    T = np.linspace(0.0, 2.0, 2001)
    with pytest.raises(SimulationError) as caught:
        mrdamper.simulate(relay, T, 0, X0=[0.1], backend="compiled")
    message = str(caught.value)
    at = float(re.search(r"collapsed at t = ([0-9.e-]+) s", message)[1])
    assert 0.2 <= at <= 0.2 + 2 * integrator.SLIDE_SPAN_S, message
    assert "declare it (blocks.Crossing" in message and "\n" not in message
    # before the slide, the run is the relay's: x = 0.1 - t / 2
    early = mrdamper.simulate(relay, T[T <= 0.19], 0, X0=[0.1],
                              backend="compiled")
    np.testing.assert_allclose(early.outputs[0], 0.1 - 0.5 * early.time,
                               atol=1e-9)
