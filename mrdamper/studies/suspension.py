"""The damper in a quarter car: what a ride is (vehicle, damper,
controller, road), its diagram and scenario, the LQR design of
clipped-optimal control, and the run's ride figures.

Controllers (:data:`CONTROLLERS`), each a choice of the blocks that make
the damper's current (:func:`controller_blocks`):

- ``passive``: a constant current (the diagram's input ``i``);
- ``skyhook``, ``groundhook``, ``hybrid``: a desired force
  (:mod:`mrdamper.blocks.control`), tracked by the Eq 3.1 loop of Fig 3.21;
- ``skyhook-on-off``: Imax or Imin from the skyhook condition, directly;
- ``clipped-optimal``: the LQR's desired force and the measured one give
  Imax or Imin directly (Dyke et al. 1996).
"""

from collections import defaultdict
from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np

from mrdamper.blocks.control import (clipped_optimal, clipped_optimal_switch,
                                     force_tracking_controller, groundhook,
                                     hybrid, skyhook, skyhook_on_off)
from mrdamper.blocks.static_maps import optimal_force, viscous_damper
from mrdamper.diagrams.quarter_car import (quarter_car_diagram,
                                           quarter_car_subsystems)
from mrdamper.constants.errors import InputError
from mrdamper.constants.validation import check_command
from mrdamper.engine.simulation import (DEFAULT_SOLVER, Scenario, Solver,
                                        Switching)
from mrdamper.constants.thesis import CURRENT_MIN_A
from mrdamper.constants.units import COMMAND_RANGES
from mrdamper.constants.vehicle import (CLIPPED_FORCE_BAND_N, CONTROLLER_GAINS,
                                        CONTROLLERS, DAMPER_KINDS,
                                        VEHICLE_UNITS, INNER_LOOP_GAINS,
                                        LQR_LIMITS, PASSIVE_DAMPING_N_S_PER_M,
                                        QUARTER_CAR)

#: The parameter of each damper model that carries its force at rest,
#: which a ride sets to 0: the thesis's two's x0, the others' f0.
OFFSET = defaultdict(lambda: "f0", {"bw": "x0", "mbw": "x0"})

#: The outer laws whose desired force the Eq 3.1 loop tracks.
FORCE_LAWS = {"skyhook": skyhook, "groundhook": groundhook,
              "hybrid": hybrid}

#: The parameters of each controller, besides the current limits.
CONTROLLER_PARAMS = {
    "passive": (),
    "skyhook": ("c_sky", "gain_b", "gain_g"),
    "groundhook": ("c_ground", "gain_b", "gain_g"),
    "hybrid": ("c_sky", "c_ground", "hybrid_weight", "gain_b", "gain_g"),
    "skyhook-on-off": (),
    "clipped-optimal": ("k_travel", "k_body", "k_tyre", "k_wheel",
                        "force_band"),
}


def controller_blocks(controller, force_band=None):
    """The blocks that make the current under ``controller`` (none for
    ``passive``); clipped-optimal with a ``force_band`` of 0 is Dyke's
    step itself, its switch latched
    (:func:`mrdamper.blocks.control.clipped_optimal_switch`)."""
    if controller == "passive":
        return []
    if controller in FORCE_LAWS:
        return [FORCE_LAWS[controller](), force_tracking_controller()]
    if controller == "skyhook-on-off":
        return [skyhook_on_off()]
    if controller == "clipped-optimal":
        if force_band == 0:
            return [optimal_force(), clipped_optimal_switch()]
        return [optimal_force(), clipped_optimal()]
    raise InputError(f"--controller: unknown controller {controller!r}; "
                     f"allowed: {', '.join(CONTROLLERS)}")


def linear_quarter_car(vehicle=QUARTER_CAR):
    """The quarter car with an ideal force actuator in place of the damper,
    linearized from its own blocks, in the coordinates that make a road of
    white velocity a stationary input.

    Returns
    -------
    A, B, G, C, D : ndarray
        d/dt q = A q + B F + G zr_dot, outputs (zs_ddot, x, tyre_load) =
        C q + D F, with q = (x, zs_dot, zu - zr, zu_dot).
    """
    import control as ct
    car = ct.interconnect(quarter_car_subsystems(), inplist=["F", "zr"],
                          inputs=["F", "zr"],
                          outlist=["zs_ddot", "x", "tyre_load"],
                          outputs=["zs_ddot", "x", "tyre_load"],
                          ignore_outputs=["stroke.xdot"],
                          params=dict(vehicle))
    linear = ct.linearize(car, np.zeros(car.nstates), [0.0, 0.0],
                          params=dict(vehicle))
    A, B, C, D = (np.asarray(m, dtype=float) for m in
                  (linear.A, linear.B, linear.C, linear.D))
    # states (zs, zs_dot, zu, zu_dot) -> q; a road step moving the whole
    # car with it (zs = zu = zr) exerts no force, so zr drops out
    T = np.array([[1.0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 1, 0],
                  [0, 0, 0, 1]])
    translation = np.array([1.0, 0, 1, 0])
    scale = np.abs(A).max()
    if (np.abs(A @ translation + B[:, 1]).max() > 1e-9 * scale
            or np.abs(C @ translation + D[:, 1]).max() > 1e-9 * scale):
        raise AssertionError("the quarter car is not invariant to a common "
                             "translation of car and road")
    Tinv = np.linalg.inv(T)
    return (T @ A @ Tinv, T @ B[:, :1], -np.array([[0.0], [0], [1], [0]]),
            C @ Tinv, D[:, :1])


def lqr_gains(vehicle=QUARTER_CAR, limits=LQR_LIMITS):
    """The clipped-optimal controller's desired-force gain, by
    ``control.lqr`` on :func:`linear_quarter_car`.

    The cost is the integral of sum_k (y_k / limit_k)^2 + (F / limit_F)^2
    over the outputs y = (zs_ddot, x, tyre_load) (Bryson's rule;
    :data:`mrdamper.constants.vehicle.LQR_LIMITS`); the body acceleration
    depends on
    F directly, hence the cross weight N.

    Returns
    -------
    dict
        ``k_travel``, ``k_body``, ``k_tyre``, ``k_wheel``: Fc = -K q.
    """
    import control as ct
    A, B, _, C, D = linear_quarter_car(vehicle)
    W = np.diag([1.0 / limits[k] ** 2 for k in
                 ("body_acceleration", "suspension_travel", "tyre_load")])
    Q, N = C.T @ W @ C, C.T @ W @ D
    R = D.T @ W @ D + 1.0 / limits["force"] ** 2
    K, _, _ = ct.lqr(A, B, Q, R, N)
    return dict(zip(("k_travel", "k_body", "k_tyre", "k_wheel"),
                    np.asarray(K, dtype=float).ravel().tolist()))


def _positive(name, value, option):
    if not (np.isfinite(value) and value > 0):
        raise InputError(f"{option}: {name} = {value!r} is outside the "
                         f"allowed range: a finite number > 0")


def check_vehicle(vehicle, where="vehicle", complete=False):
    """``vehicle`` with every key known and every value a finite positive
    number (and, ``complete``, every key of
    :data:`mrdamper.constants.vehicle.QUARTER_CAR` given); :class:`InputError`
    naming the key otherwise."""
    unknown = sorted(set(vehicle) - set(QUARTER_CAR))
    if unknown:
        raise InputError(f"{where}: unknown key {unknown[0]!r}; allowed: "
                         f"{', '.join(QUARTER_CAR)}")
    missing = [k for k in QUARTER_CAR if k not in vehicle]
    if complete and missing:
        raise InputError(f"{where}: missing key {missing[0]!r}; a vehicle "
                         f"gives all of {', '.join(QUARTER_CAR)}")
    for key, value in vehicle.items():
        good = (isinstance(value, (int, float)) and not isinstance(value, bool)
                and np.isfinite(value) and value > 0)
        if not good:
            raise InputError(f"{where}: {key} = {value!r} is outside the "
                             f"allowed range: a finite number > 0 "
                             f"({VEHICLE_UNITS[key]})")
    checked = {k: float(v) for k, v in vehicle.items()}
    if complete:
        check_road_vehicle(checked, where)
    return checked


def vehicle_modes(vehicle):
    """The quarter car's body and wheel-hop frequencies (Hz), each of its
    mass on its springs with the other mass held: body on ks in series
    with kt, wheel on ks + kt."""
    ms, mu, ks, kt = (vehicle[k] for k in ("ms", "mu", "ks", "kt"))
    body = np.sqrt(ks * kt / (ks + kt) / ms) / (2 * np.pi)
    wheel = np.sqrt((ks + kt) / mu) / (2 * np.pi)
    return float(body), float(wheel)


def check_road_vehicle(vehicle, where="vehicle"):
    """Refuse a quarter car no road vehicle is: a corner heavier than
    :data:`mrdamper.constants.vehicle.MAX_CORNER_MASS_KG`, or a body or
    wheel-hop mode outside the band ISO 2631-1's Wk weighting covers
    (f1 to f2, :data:`mrdamper.constants.iso2631.WK`), where the ride
    metrics would weigh nothing the car does."""
    from mrdamper.constants.iso2631 import WK
    from mrdamper.constants.vehicle import MAX_CORNER_MASS_KG
    mass = vehicle["ms"] + vehicle["mu"]
    if mass > MAX_CORNER_MASS_KG:
        raise InputError(
            f"{where}: ms + mu = {mass:g} kg is outside the allowed range: "
            f"at most {MAX_CORNER_MASS_KG:g} kg, half the heaviest axle "
            f"load the EU allows a road vehicle (11.5 t, Directive "
            f"96/53/EC)")
    low, high = WK["f1"], WK["f2"]
    for (name, keys), frequency in zip(
            (("body mode", "ms, ks, kt"), ("wheel-hop mode", "mu, ks, kt")),
            vehicle_modes(vehicle)):
        if not low <= frequency <= high:
            raise InputError(
                f"{where}: the {name} of {keys} is at {frequency:.3g} Hz, "
                f"outside the allowed range: {low:g} to {high:g} Hz, the "
                f"band ISO 2631-1's Wk weighting covers")


@dataclass(frozen=True)
class Ride:
    """One run of the damper in the quarter car (data, so it can be sent
    to worker processes).

    Parameters
    ----------
    road : mrdamper.studies.roads.Road
    controller : str
        One of :data:`CONTROLLERS`.
    damper : str
        One of :data:`DAMPER_KINDS`.
    damper_params : mapping
        Overrides of the damper model's parameters (Table 3.1 by default).
        Their force at rest, the -k x0 of a fitted offset
        (:meth:`preload`), is left to the car's static equilibrium: the
        car runs with x0 = 0 (f0 = 0 for the other models,
        :data:`OFFSET`).
    command_unit : str
        The unit of the damper's command (a key of
        :data:`mrdamper.constants.units.COMMAND_RANGES`): ``"A"``, the
        thesis's current, or ``"V"``, the driver voltage of a damper
        fitted to a measured record (its parameter file's ``"command"``).
        The controllers command its range (:meth:`command_range`).
    current : float
        The passive MR damper's constant command (in ``command_unit``).
    damping : float
        The linear damper's c (N s/m).
    vehicle : mapping
        Overrides of :data:`mrdamper.constants.vehicle.QUARTER_CAR`.
    gains : mapping
        Overrides of the controller's gains
        (:data:`mrdamper.constants.vehicle.CONTROLLER_GAINS`,
        :data:`mrdamper.constants.vehicle.INNER_LOOP_GAINS`, the LQR gains of
        :func:`lqr_gains`, ``i_min``, ``i_max``).
    duration : float, optional
        The road's own duration by default.
    samples_per_second : float, optional
        By default :func:`ride_rate` of the road.
    solver : mrdamper.engine.simulation.Solver
    backend : str, optional
        The scenario's backend (:class:`mrdamper.engine.simulation.Scenario`).
    switching : mrdamper.engine.restarts.Switching
        How a latched switch changes state (the hard clipped-optimal law,
        ``force_band`` 0): exactly, or with a hysteresis band or a
        minimum dwell time (the scenario's).
    name : str, optional
    """
    road: object
    controller: str = "passive"
    damper: str = "bw"
    damper_params: Mapping[str, float] = field(default_factory=dict)
    command_unit: str = "A"
    current: float = CURRENT_MIN_A
    damping: float = PASSIVE_DAMPING_N_S_PER_M
    vehicle: Mapping[str, float] = field(default_factory=dict)
    gains: Mapping[str, float] = field(default_factory=dict)
    duration: float | None = None
    samples_per_second: float | None = None
    solver: Solver = DEFAULT_SOLVER
    backend: str | None = None
    name: str | None = None
    switching: Switching = Switching()

    def __post_init__(self):
        if self.controller not in CONTROLLERS:
            raise InputError(f"--controller: unknown controller "
                             f"{self.controller!r}; allowed: "
                             f"{', '.join(CONTROLLERS)}")
        from mrdamper.engine.runs import DAMPERS
        if self.damper not in DAMPER_KINDS and self.damper not in DAMPERS:
            raise InputError(f"--damper: unknown damper {self.damper!r}; "
                             f"allowed: {', '.join(DAMPER_KINDS)}, or a "
                             f"parameter file of {', '.join(DAMPERS)}")
        if self.damper in DAMPERS and "xddot" in \
                DAMPERS[self.damper]().input_labels:
            raise InputError(f"--params: the {self.damper} model switches on "
                             f"the acceleration, which the quarter car does "
                             f"not give its damper")
        if self.damper == "linear" and self.controller != "passive":
            raise InputError(f"--controller: {self.controller} needs a "
                             f"damper with a current input; the linear "
                             f"damper takes --controller passive only")
        check_vehicle(self.vehicle)
        if self.command_unit not in COMMAND_RANGES:
            raise InputError(f"command unit {self.command_unit!r}: allowed: "
                             f"{', '.join(COMMAND_RANGES)}")
        if self.damper != "linear":
            check_command("--current", self.current, self.command_unit)
        if self.duration is None:
            object.__setattr__(self, "duration", self.road.duration)
        _positive("duration", self.duration, "--duration")
        if self.samples_per_second is None:
            object.__setattr__(self, "samples_per_second",
                               ride_rate(self.road))
        if self.name is None:
            object.__setattr__(self, "name", self.label())

    def label(self):
        """A short name of the run: controller, damper, road."""
        what = self.controller
        if self.damper == "linear":
            what = f"linear {self.damping:g} N s/m"
        elif self.controller == "passive":
            what = f"passive {self.current:g} {self.command_unit}"
        return f"{what} ({self.damper}), road {self.road.label()}"

    def vehicle_params(self):
        """The quarter car's parameters."""
        return {**QUARTER_CAR, **self.vehicle}

    def command_range(self):
        """(lowest, highest) command of the damper (in
        :attr:`command_unit`): 0-5 A, or the driver's 0-2.25 V."""
        return COMMAND_RANGES[self.command_unit]

    def inner_loop_gains(self):
        """The Eq 3.1 loop's default gains for this damper's command: B
        (per N) scaled by the command range's width against the thesis's
        0-5 A, so that a force error commands the same fraction of the
        range whatever its unit; G as it is."""
        low, high = self.command_range()
        base_low, base_high = COMMAND_RANGES["A"]
        scale = (high - low) / (base_high - base_low)
        return {**INNER_LOOP_GAINS,
                "gain_b": INNER_LOOP_GAINS["gain_b"] * scale}

    def preload(self):
        """The damper's force at rest (N) that the car runs without:
        -k x0, the spring of its model at its offset x0 (k1 of the
        modified model; k0(I) = k0a + k0b I of the Bouc-Wen model, at the
        passive command or the controller's lowest). An offset a fit finds
        is the test rig's (its load cell's zero, the accumulator's preload
        at the rig's mid-stroke), and a constant force in the car is
        carried by its static equilibrium as its weight is, so the car
        runs with x0 = 0 (for the Bouc-Wen model the part k0b I x0 that
        changes with the command goes with it). 0 for Table 3.1's columns
        and the linear damper; f0 for the other models."""
        if self.damper == "linear":
            return 0.0
        from mrdamper.constants.zoo import PARAMETERS
        p = {**PARAMETERS[self.damper], **self.damper_params}
        if self.damper not in ("bw", "mbw"):
            return float(p.get("f0", 0.0))
        if self.damper == "mbw":
            spring = p["k1"]
        else:
            command = (self.current if self.controller == "passive"
                       else self.controller_params()["i_min"])
            spring = p["k0a"] + p["k0b"] * command
        return float(-spring * p["x0"])

    def controller_params(self):
        """The controller's parameters, defaults overridden by ``gains``
        (the LQR gains designed on this vehicle for clipped-optimal; the
        command limits the damper's :meth:`command_range`)."""
        low, high = self.command_range()
        defaults = {**CONTROLLER_GAINS, **self.inner_loop_gains(),
                    "i_min": low, "i_max": high,
                    "force_band": CLIPPED_FORCE_BAND_N}
        if self.controller == "clipped-optimal":
            defaults.update(lqr_gains(self.vehicle_params()))
        wanted = CONTROLLER_PARAMS[self.controller] + ("i_min", "i_max")
        unknown = sorted(set(self.gains) - set(defaults))
        if unknown:
            raise InputError(f"gains: unknown gain {unknown[0]!r}")
        merged = {**defaults, **self.gains}
        if self.controller == "passive":
            return {}
        return {k: merged[k] for k in wanted}

    def params(self):
        """Every parameter of the run's diagram that differs from a block
        default: vehicle, damper, controller."""
        damper = ({"c": self.damping} if self.damper == "linear"
                  else {**self.damper_params, OFFSET[self.damper]: 0.0})
        return {**self.vehicle_params(), **damper, **self.controller_params()}

    def damper_system(self):
        """The damper subsystem."""
        if self.damper == "linear":
            return viscous_damper()
        from mrdamper.engine.runs import DAMPERS
        return DAMPERS[self.damper]()

    def diagram(self):
        """The run's quarter-car diagram."""
        params = self.params()
        band = params.get("force_band")
        if band == 0:
            params.pop("force_band")     # the step itself has no band
        return quarter_car_diagram(self.damper_system(), self.road.source(),
                                   controller_blocks(self.controller, band),
                                   params=params)

    def scenario(self):
        """The run as a :class:`mrdamper.engine.simulation.Scenario` of its
        diagram."""
        inputs = ({"i": self.current} if self.damper != "linear"
                  and self.controller == "passive" else {})
        return Scenario(self.name, model=self.damper, inputs=inputs,
                        duration=self.duration,
                        samples_per_second=self.samples_per_second,
                        params={k: v for k, v in self.params().items()
                                if k != "force_band" or v != 0},
                        solver=self.solver, backend=self.backend,
                        switching=self.switching,
                        edges=tuple(t for t in (metrics_discard(self),)
                                    if t > 0))

    def with_(self, **changes):
        """The same ride with ``changes``."""
        return replace(self, **changes)

    def describe(self):
        """What the run was, for ``--json`` and the report."""
        controller = {"name": self.controller, **self.controller_params()}
        if self.controller == "passive" and self.damper != "linear":
            controller[f"current_{self.command_unit}"] = self.current
        damper = {"model": self.damper}
        if self.damper == "linear":
            damper["damping_N_s_per_m"] = self.damping
        else:
            damper["params"] = dict(self.damper_params) or "Table 3.1"
            damper["command_unit"] = self.command_unit
            damper["preload_N"] = self.preload()
        return {"vehicle": self.vehicle_params(), "damper": damper,
                "controller": controller, "road": self.road.describe(),
                "duration_s": self.duration,
                "samples_per_second": self.samples_per_second,
                "solver": self.solver.as_dict()}


def ride_rate(road):
    """The output rate of a ride: 20 samples per period of the road's
    fastest component, at least 1000 per second (the Wk weighting of ISO
    2631-1 passes up to 100 Hz)."""
    return float(max(1000.0, 20.0 * road.fastest_hz()))


def initial_state(diagram, road):
    """The car at rest on the road at t = 0: body and wheel at zr(0),
    springs at their static deflection, every velocity and every other
    state (the damper's) 0. So a run starts without the jump of tyre load
    a car dropped onto a road at zr(0) != 0 would have.

    At rest rather than moving with the road: with zs_dot = zu_dot =
    zr_dot(0), the stroke rate xdot = zs_dot - zu_dot would start at 0
    with zero slope, the difference of two equal numbers, and for the
    first microseconds be rounding noise of either sign; a law that
    switches on its sign (skyhook, groundhook) would then chatter at every
    right-hand-side call. From rest, xdot grows from 0 as a small number
    of one sign.
    """
    zr = float(np.ravel(road.profile(np.zeros(1))[0])[0])
    state = np.zeros(diagram.nstates)
    for k, label in enumerate(diagram.state_labels):
        if label in ("quarter_car_zs", "quarter_car_zu"):
            state[k] = zr
    return state


def simulate_ride(ride, rows=None, diagram=None, statistics=None,
                  progress=None):
    """Simulate ``ride`` from :func:`initial_state`; yields its response
    in chunks of at least ``rows`` output times (all at once when None),
    as :func:`mrdamper.engine.simulation.chunks`, every step the solver
    takes shown to ``statistics`` if given (:func:`ride_statistics`), the
    simulated time to ``progress`` as it goes."""
    from mrdamper.engine.simulation import chunks
    diagram = diagram or ride.diagram()
    yield from chunks(diagram, ride.scenario(),
                      initial_state(diagram, ride.road), rows=rows,
                      observer=statistics, progress=progress)


def prepare_ride(ride):
    """The compiled code of ``ride``'s diagram generated and compiled
    (:func:`mrdamper.engine.simulation.prepare`; module-level, for worker
    processes)."""
    from mrdamper.engine.simulation import prepare
    return prepare(ride.diagram(), ride.scenario())


def run_ride(ride, diagram=None, statistics=None):
    """:func:`simulate_ride` whole: one response (a module-level function,
    so that worker processes can run rides)."""
    return next(simulate_ride(ride, diagram=diagram, statistics=statistics))


#: The signals :func:`ride_statistics` follows, and the current where the
#: controller makes it.
RIDE_SIGNALS = ("zs_ddot", "x", "tyre_load", "F")


def metrics_discard(ride):
    """The start (s) the ride metrics leave out: none for a bump or a
    sweep (from rest), the Wk filter's settling time
    (:data:`mrdamper.studies.ridemetrics.WK_SETTLING_S`, 3.9 s) on a random
    road, at most half the run."""
    from mrdamper.studies.ridemetrics import WK_SETTLING_S
    if ride.road.kind != "random":
        return 0.0
    return min(WK_SETTLING_S, 0.5 * ride.duration)


def static_tyre_load(ride):
    """The tyre's static load (ms + mu) g (N)."""
    from mrdamper.constants.vehicle import STANDARD_GRAVITY
    car = ride.vehicle_params()
    return (car["ms"] + car["mu"]) * STANDARD_GRAVITY


def ride_statistics(ride, diagram):
    """The observer that gathers ``ride``'s metrics from its steps as they
    are integrated (:class:`mrdamper.studies.runstatistics.RunStatistics`):
    :data:`RIDE_SIGNALS` (and the current ``i`` where ``diagram`` outputs
    it) over the window after :func:`metrics_discard`, the body
    acceleration's Wk weighting, and the time the dynamic tyre load spends
    below minus the static load."""
    from mrdamper.studies.runstatistics import RunStatistics
    signals = RIDE_SIGNALS + (("i",) if "i" in diagram.output_labels
                              else ())
    return RunStatistics(signals, window_start=metrics_discard(ride),
                         weighted="zs_ddot",
                         below=("tyre_load", -static_tyre_load(ride)))


def metrics_of(ride, statistics):
    """The ride metrics of a run of ``ride`` from its
    :func:`ride_statistics` (SI units), over the window after
    :func:`metrics_discard`: ``body_acceleration_rms`` (m/s^2),
    ``body_acceleration_wk_rms`` (m/s^2, ISO 2631-1 Wk, the filter from
    rest at t = 0), ``suspension_travel_rms`` (m), ``suspension_travel_max``
    (m, the largest |x|, located), ``tyre_load_rms`` (N); each RMS is
    sqrt(integral of the square dt / the window's length), integrated over
    the solver's steps. The signals are taken as given (no mean
    removed)."""
    return {
        "body_acceleration_rms": statistics.rms("zs_ddot"),
        "body_acceleration_wk_rms": statistics.weighted_rms(),
        "suspension_travel_rms": statistics.rms("x"),
        "suspension_travel_max": statistics.peak("x"),
        "tyre_load_rms": statistics.rms("tyre_load"),
    }


def metrics_from(ride, t, body_acceleration, travel, tyre_load):
    """The ride metrics of sampled traces of ``ride``
    (:func:`mrdamper.studies.ridemetrics.ride_metrics`: each RMS the mean of
    the samples' squares, the largest travel the largest sample), over the
    same window as :func:`metrics_of`: for a record given as samples."""
    from mrdamper.studies.ridemetrics import ride_metrics
    return ride_metrics(t, body_acceleration, travel, tyre_load,
                        discard=metrics_discard(ride))


def validity_warnings(ride, statistics):
    """Where the run left what the model holds for: the stroke beyond the
    damper's +-:data:`mrdamper.constants.thesis.STROKE_M`, and the tyre lifting
    off
    the road (the dynamic tyre load below minus the static load
    (ms + mu) g; the model keeps the tyre on the road), from the run's
    :func:`ride_statistics` over the whole run. One line each, none when
    the run stayed inside."""
    from mrdamper.constants.thesis import STROKE_M
    static = static_tyre_load(ride)
    warnings = []
    largest = statistics.peak("x", "run")
    if largest > STROKE_M:
        warnings.append(f"the suspension travel reaches {largest:.3g} m, "
                        f"beyond the damper's stroke of +-{STROKE_M:g} m")
    lifted = statistics.fraction_below()
    if lifted > 0:
        warnings.append(f"the tyre would leave the road for {100 * lifted:.3g}"
                        f" % of the run (dynamic tyre load below -{static:.0f}"
                        f" N, the static load); the model keeps it on the "
                        f"road")
    return warnings
