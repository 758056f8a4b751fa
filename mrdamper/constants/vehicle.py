"""Every number of the quarter-car study that does not come from the
thesis, in one place, with where it comes from.

The thesis studies its damper for semi-active suspension (Chapters 1-2)
but never puts it in a vehicle; none of these values is the thesis's.
The ISO road and weighting values are in :mod:`mrdamper.constants.iso8608` and
:mod:`mrdamper.constants.iso2631`.
"""

from types import MappingProxyType

#: The controllers ``mrdamper ride`` offers
#: (:mod:`mrdamper.studies.suspension`).
CONTROLLERS = ("passive", "skyhook", "skyhook-on-off", "groundhook",
               "hybrid", "clipped-optimal")
#: The dampers: the thesis's two models, and the linear viscous one.
DAMPER_KINDS = ("bw", "mbw", "linear")

#: The quarter car (2 DOF): sprung mass ``ms`` (kg), unsprung mass ``mu``
#: (kg), suspension spring ``ks`` (N/m), tyre stiffness ``kt`` (N/m). A
#: widely used example passenger-car corner (body mode about 1.1 Hz, wheel
#: hop about 9.3 Hz), as the project's
#: domain notes (``NOTES-domain.md``, "Semi-active suspension") record it.
QUARTER_CAR = MappingProxyType({
    "ms": 300.0,        # kg
    "mu": 60.0,         # kg
    "ks": 16_000.0,     # N/m
    "kt": 190_000.0,    # N/m
})

#: Standard gravity (m/s^2), the 3rd CGPM's (1901) conventional value: the
#: static tyre load (ms + mu) g the dynamic one is judged against (the
#: tyre leaves the road where kt (zr - zu) < -(ms + mu) g).
STANDARD_GRAVITY = 9.80665

#: The heaviest corner a road vehicle has: ms + mu at most half the
#: heaviest axle load the EU allows, a single driving axle's 11.5 t
#: (Council Directive 96/53/EC, Annex I, 3.2), over its two wheel ends.
MAX_CORNER_MASS_KG = 11_500.0 / 2

#: The keys a ``--vehicle`` file may hold, with their units.
VEHICLE_UNITS = MappingProxyType({"ms": "kg", "mu": "kg", "ks": "N/m",
                                  "kt": "N/m"})

#: The passive damping of that car (N s/m), the same source: the linear
#: viscous damper the MR damper is compared with (about 0.35 of the body
#: mode's critical damping 2 sqrt(ks ms) = 4382 N s/m).
PASSIVE_DAMPING_N_S_PER_M = 1000.0

#: Outer-controller gains, the project's choices (not from a source; every
#: one is a parameter of ``mrdamper ride``). The skyhook and groundhook
#: dampings are about half the body's and the wheel's critical damping
#: (4382 N s/m and 2 sqrt((ks + kt) mu) = 7031 N s/m), the hybrid weight
#: an even mix.
CONTROLLER_GAINS = MappingProxyType({
    "c_sky": 2000.0,        # N s/m, skyhook damping (Karnopp et al. 1974)
    "c_ground": 2000.0,     # N s/m, groundhook damping
    "hybrid_weight": 0.5,   # -, 1 is skyhook only, 0 groundhook only
})

#: The Eq 3.1 inner loop's gains in the car, the project's choice: the
#: thesis's Section 4.3 gains were found by trial for its 950 N test
#: waveforms (two of them with a negative G, which does not track a
#: desired force of 0 N); here G = 1, so the loop acts on the force error
#: Fc - F itself, and B commands the full 5 A at an error of 100 N.
INNER_LOOP_GAINS = MappingProxyType({"gain_b": 0.05, "gain_g": 1.0})

#: The LQR design of the clipped-optimal controller (Dyke, Spencer, Sain
#: and Carlson 1996), the project's choice by Bryson's rule: each output's
#: weight is 1 / (its acceptable largest value)^2, for the body
#: acceleration (m/s^2), the suspension travel (m), the dynamic tyre load
#: (N) and the actuator force (N).
LQR_LIMITS = MappingProxyType({
    "body_acceleration": 1.0,   # m/s^2
    "suspension_travel": 0.05,  # m
    "tyre_load": 1000.0,        # N
    "force": 1000.0,            # N
})

#: The band of force error over which the clipped-optimal law's step from
#: Imin to Imax is spread (N), the project's choice: 1 % of the damper's
#: force range at 5 A (:func:`mrdamper.blocks.control.clipped_optimal`).
CLIPPED_FORCE_BAND_N = 10.0

# -- roads (the ISO 8608 numbers are in mrdamper.constants.iso8608)
# --------------------

#: Project choice: the speed (m/s, 72 km/h) of ``mrdamper ride``'s default
#: road, issue #13's "road C at 20 m/s".
SPEED_M_PER_S = 20.0

#: Project choices: each kind's default duration (s). 100 s of random road
#: (issue #13); the bump's 5 s leave the body mode (about 1.1 Hz, damping
#: ratio 0.2 to 0.3) 4 s to die out after the bump; the sweep's 60 s take
#: about 10 s per octave, slow beside the body mode's decay.
DURATIONS_S = MappingProxyType({"random": 100.0, "bump": 5.0,
                               "sweep": 60.0})

#: Project choices, not from a standard: the haversine bump's height (m),
#: length along the road (m) and distance from the start to the bump (m):
#: a speed-hump-like obstacle of 50 mm over 5 m, met 10 m (0.5 s at
#: 20 m/s) after the start.
BUMP_HEIGHT_M = 0.05
BUMP_LENGTH_M = 5.0
BUMP_START_M = 10.0

#: Project choices, not from a standard: the sweep's displacement amplitude
#: (m) and its frequency range (Hz), from below the body mode (about
#: 1.1 Hz) to above the wheel hop (about 10 Hz).
SWEEP_AMPLITUDE_M = 0.005
SWEEP_F_START_HZ = 0.5
SWEEP_F_STOP_HZ = 25.0
