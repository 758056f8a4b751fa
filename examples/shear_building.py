"""A two-storey shear building with the thesis's MR damper between the
ground and floor 1, under a ground motion: the damper passive at 0 A and
at 5 A, and commanded by Dyke et al.'s clipped-optimal law around an LQR,
each run by ``mrdamper.simulate`` as ``control.input_output_response``
would run it (docs/structures.md).

The building and the controller are the user's own python-control
systems (``ct.ss``); the damper, the current filter and the clipped law
are the project's blocks. Run it from the project's root:

    .venv/bin/python examples/shear_building.py [--duration 20] [--rrd run.rrd]

The ground motion is synthetic (filtered noise at 5 ms samples, a fixed
seed, scaled to 0.5 g at its peak): no earthquake record is carried.
"""

import argparse
import time

import control as ct
import numpy as np

import mrdamper
from mrdamper.blocks.control import clipped_optimal
from mrdamper.diagrams.bouc_wen import bouc_wen_damper
from mrdamper.constants.vehicle import CLIPPED_FORCE_BAND_N

#: Ground motion's sample time (s), as earthquake records are sampled.
DT = 0.005

#: A storey's mass (kg), stiffness (N/m) and damping (N s/m): a small
#: laboratory frame of two storeys (modes at 3.1 and 8.1 Hz), sized for
#: the thesis's damper (some 1 kN at 5 A).
STOREY = {"m": 1.0e3, "k": 1.0e6, "c": 2.0e3}

#: Peak ground acceleration of the synthetic record (m/s^2): 0.5 g.
PEAK_GROUND_ACCELERATION = 0.5 * 9.80665

#: The LQR's weights: the storeys' drifts and velocities, and the force.
LQR_Q = np.diag([1.0e10, 1.0e10, 1.0e6, 1.0e6])
LQR_R = 1.0e-2


def shear_building(name="building"):
    """The building, floors relative to the ground: states q1, q2, v1, v2;
    inputs the ground acceleration ``ag`` and the damper force ``F``
    between the ground and floor 1 (which puts -F on floor 1: F resists
    the damper's extension, docs/conventions.md); outputs q1, q2, v1, v2
    and the absolute accelerations a1, a2 (fed through from ag and F: D
    is not zero)."""
    m, k, c = STOREY["m"], STOREY["k"], STOREY["c"]
    M = np.diag([m, m])
    K = np.array([[2 * k, -k], [-k, k]])
    C = np.array([[2 * c, -c], [-c, c]])
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ K, -Mi @ C]])
    B = np.vstack([np.zeros((2, 2)),
                   np.column_stack([-np.ones(2), Mi @ [-1.0, 0.0]])])
    Cy = np.vstack([np.eye(4), A[2:]])
    D = np.vstack([np.zeros((4, 2)), B[2:] + [[1.0, 0.0], [1.0, 0.0]]])
    return ct.ss(A, B, Cy, D, inputs=["ag", "F"],
                 outputs=["q1", "q2", "v1", "v2", "a1", "a2"], name=name)


def ground_motion(duration, seed=3):
    """(T, ag): filtered noise at :data:`DT`, m/s^2, its peak
    :data:`PEAK_GROUND_ACCELERATION`."""
    T = np.arange(0.0, duration + DT / 2, DT)
    noise = np.random.default_rng(seed).normal(size=len(T))
    ag = np.convolve(noise, np.ones(6) / 6, mode="same")
    return T, PEAK_GROUND_ACCELERATION * ag / np.max(np.abs(ag))


def passive(building=None):
    """The building with the damper between the ground and floor 1: x the
    floor's drift q1, xdot its velocity v1; inputs ``ag`` and the damper's
    constant current ``i``; outputs the drifts, floor 1's absolute
    acceleration and the damper's force."""
    building = building or shear_building()
    return ct.interconnect(
        [building, bouc_wen_damper()],
        connections=[["building.F", "bouc_wen_damper.F"],
                     ["bouc_wen_damper.x", "building.q1"],
                     ["bouc_wen_damper.xdot", "building.v1"]],
        inplist=["building.ag", "bouc_wen_damper.i"], inputs=["ag", "i"],
        outlist=["building.q1", "building.q2", "building.a1",
                 "bouc_wen_damper.F"],
        outputs=["q1", "q2", "a1", "F"], name="passive", check_unused=False)


def lqr_gain(building=None):
    """The LQR state feedback of an ideal force actuator where the damper
    is (``control.lqr`` on the building's F input)."""
    building = building or shear_building()
    actuator = ct.ss(building.A, building.B[:, [1]], np.eye(4),
                     np.zeros((4, 1)))
    K, _, _ = ct.lqr(actuator, LQR_Q, LQR_R)
    return K


def clipped_optimal_structure(building=None, i_max=5.0):
    """The damper commanded by the clipped-optimal law (Dyke, Spencer,
    Sain and Carlson 1996): the LQR's desired force Fc = -K x, a user's
    static ``ct.ss``, and the project's clipped law
    (:func:`mrdamper.blocks.control.clipped_optimal`) between 0 and ``i_max``,
    its
    step taken over the quarter car's band of force error (a hard step
    slides on F = Fc and chatters: docs/conventions.md)."""
    building = building or shear_building()
    K = lqr_gain(building)
    lqr = ct.ss(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((1, 0)), -K,
                inputs=["q1", "q2", "v1", "v2"], outputs=["Fc"], name="lqr")
    law = clipped_optimal({"i_min": 0.0, "i_max": i_max,
                           "force_band": CLIPPED_FORCE_BAND_N})
    return ct.interconnect(
        [building, bouc_wen_damper(), lqr, law],
        connections=[["building.F", "bouc_wen_damper.F"],
                     ["bouc_wen_damper.x", "building.q1"],
                     ["bouc_wen_damper.xdot", "building.v1"],
                     ["lqr.q1", "building.q1"], ["lqr.q2", "building.q2"],
                     ["lqr.v1", "building.v1"], ["lqr.v2", "building.v2"],
                     ["clipped_optimal.Fc", "lqr.Fc"],
                     ["clipped_optimal.F", "bouc_wen_damper.F"],
                     ["bouc_wen_damper.i", "clipped_optimal.i"]],
        inplist=["building.ag"], inputs=["ag"],
        outlist=["building.q1", "building.q2", "building.a1",
                 "bouc_wen_damper.F", "clipped_optimal.i"],
        outputs=["q1", "q2", "a1", "F", "i"], name="clipped_optimal",
        check_unused=False)


def peaks(response):
    """Peak |drift| of each storey (m), floor 1's peak |acceleration|
    (m/s^2) and the damper's peak |force| (N)."""
    q1, q2 = response.outputs["q1"], response.outputs["q2"]
    found = {"drift_1_m": float(np.max(np.abs(q1))),
             "drift_2_m": float(np.max(np.abs(q2 - q1))),
             "acceleration_1_m_per_s2": float(np.max(np.abs(
                 response.outputs["a1"])))}
    if "F" in response.output_labels:
        found["force_N"] = float(np.max(np.abs(response.outputs["F"])))
    return found


def runs(duration):
    """The four runs over ``duration`` s of the ground motion: the bare
    building, the damper at 0 A and at 5 A, and clipped-optimal; each
    (response, seconds it took)."""
    T, ag = ground_motion(duration)
    cases = {
        "no damper": (shear_building(),
                      np.vstack([ag, np.zeros_like(ag)])),
        "passive 0 A": (passive(), np.vstack([ag, np.zeros_like(ag)])),
        "passive 5 A": (passive(), np.vstack([ag, np.full_like(ag, 5.0)])),
        "clipped-optimal": (clipped_optimal_structure(), ag),
    }
    done = {}
    for label, (system, U) in cases.items():
        start = time.perf_counter()
        response = mrdamper.simulate(system, T, U)
        done[label] = (response, time.perf_counter() - start)
    return done


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=20.0,
                        help="seconds of ground motion (default 20)")
    parser.add_argument("--rrd", help="also log the clipped-optimal run to "
                                      "this Rerun file")
    args = parser.parse_args(argv)
    if not 0 < args.duration <= 600:
        parser.error("--duration: give 0 < seconds <= 600")
    done = runs(args.duration)
    print(f"{'run':<16} {'drift 1 (mm)':>12} {'drift 2 (mm)':>12} "
          f"{'a1 (m/s^2)':>10} {'force (N)':>9} {'time (s)':>8}")
    for label, (response, seconds) in done.items():
        p = peaks(response)
        print(f"{label:<16} {1e3 * p['drift_1_m']:12.2f} "
              f"{1e3 * p['drift_2_m']:12.2f} "
              f"{p['acceleration_1_m_per_s2']:10.2f} "
              f"{p.get('force_N', 0.0):9.1f} {seconds:8.2f}")
    if args.rrd:
        mrdamper.traces(done["clipped-optimal"][0], args.rrd,
                        name="clipped_optimal",
                        units={"q1": "m", "q2": "m", "a1": "m/s^2",
                               "ag": "m/s^2"})
        print(f"wrote {args.rrd}")


if __name__ == "__main__":
    main()
