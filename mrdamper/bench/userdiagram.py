"""The user's own diagram of issue 33, timed: a 2-storey shear building
(``control.ss``, its absolute accelerations fed through from the ground
motion and the damper force) with the Bouc-Wen damper of Fig 3.11 between
the ground and floor 1, under 20 s of ground motion sampled every 5 ms
(filtered noise, a fixed seed: there is no El Centro record here).

``mrdamper.simulate`` (the compiled backend) against
``control.input_output_response``: its default solver (RK45, SciPy's
tolerances) for the speed ratio, and LSODA at rtol 1e-8 as the reference
for the agreement of the peak drift and the peak damper force.
``mrdamper bench --user-diagram`` prints it."""

import time

import numpy as np
import control as ct

from mrdamper.diagrams.bouc_wen import bouc_wen_damper

#: The record: its length (s), its sample interval (s), the seed.
DURATION_S, SAMPLE_S, SEED = 20.0, 0.005, 1940


def shear_building(name="building"):
    """Floors of 2 t on storeys of 4 MN/m, 2 % Rayleigh damping at both
    modes; states q1, q2 (relative to the ground), v1, v2; inputs ``ag``
    (m/s^2), ``F`` (N, the damper's force on floor 1, from the ground);
    outputs q1, q2, v1, v2 and the absolute accelerations a1, a2."""
    M = np.diag([2.0e3, 2.0e3])
    K = np.array([[8.0e6, -4.0e6], [-4.0e6, 4.0e6]])
    w = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real))
    a0, a1 = np.linalg.solve([[1 / (2 * w[0]), w[0] / 2],
                              [1 / (2 * w[1]), w[1] / 2]], [0.02, 0.02])
    C = a0 * M + a1 * K
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ K, -Mi @ C]])
    B = np.vstack([np.zeros((2, 2)),
                   np.column_stack([-np.ones(2), Mi @ [-1.0, 0.0]])])
    Cy = np.vstack([np.eye(4), A[2:]])
    D = np.vstack([np.zeros((4, 2)), B[2:] + [[1.0, 0.0], [1.0, 0.0]]])
    return ct.ss(A, B, Cy, D, inputs=["ag", "F"],
                 outputs=["q1", "q2", "v1", "v2", "a1", "a2"], name=name)


def structure():
    """The building with the damper between ground and floor 1."""
    return ct.interconnect(
        [shear_building(), bouc_wen_damper()],
        connections=[["building.F", "bouc_wen_damper.F"],
                     ["bouc_wen_damper.x", "building.q1"],
                     ["bouc_wen_damper.xdot", "building.v1"]],
        inplist=["building.ag", "bouc_wen_damper.i"], inputs=["ag", "i"],
        outlist=["building.q1", "building.q2", "building.a2",
                 "bouc_wen_damper.F"],
        outputs=["q1", "q2", "a2", "F"], name="structure",
        check_unused=False)


def ground_motion(duration=DURATION_S):
    """Times and ground accelerations (m/s^2): white noise through a
    moving average of 8 samples, scaled to a peak of 3 m/s^2."""
    T = np.arange(0.0, duration + SAMPLE_S / 2, SAMPLE_S)
    noise = np.random.default_rng(SEED).normal(size=len(T))
    ag = np.convolve(noise, np.ones(8) / 8, mode="same")
    return T, 3.0 * ag / np.max(np.abs(ag))


def peaks(response):
    """Peak drift of storeys 1 and 2 (m) and peak damper force (N)."""
    q1, q2 = response.outputs[0], response.outputs[1]
    return {"drift 1": float(np.max(np.abs(q1))),
            "drift 2": float(np.max(np.abs(q2 - q1))),
            "force": float(np.max(np.abs(response.outputs[3])))}


def user_diagram_case(duration=DURATION_S, current=1.0):
    """Run the case; the timings (s), the peaks of each run and their
    errors against the reference."""
    from mrdamper import simulate
    system = structure()
    T, ag = ground_motion(duration)
    U = np.vstack([ag, np.full_like(ag, current)])
    started = time.perf_counter()
    first = simulate(system, T, U, backend="compiled")
    cold = time.perf_counter() - started
    started = time.perf_counter()
    ours = simulate(system, T, U, backend="compiled")
    warm = time.perf_counter() - started
    started = time.perf_counter()
    default = ct.input_output_response(system, T, U)
    default_s = time.perf_counter() - started
    started = time.perf_counter()
    reference = ct.input_output_response(
        system, T, U, solve_ivp_method="LSODA",
        solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-10})
    reference_s = time.perf_counter() - started
    expected = peaks(reference)
    result = {"duration": duration, "samples": len(T),
              "backend": first.backend, "solver": ours.solver["text"],
              "mrdamper first run s": cold, "mrdamper s": warm,
              "input_output_response s": default_s,
              "input_output_response LSODA 1e-8 s": reference_s,
              "speed ratio": default_s / warm, "reference": expected}
    for name, response in (("mrdamper", ours),
                           ("input_output_response", default)):
        found = peaks(response)
        result[name] = {key: {"peak": value, "relative error": abs(
            value - expected[key]) / expected[key]}
            for key, value in found.items()}
    return result


def format_user_diagram(result):
    """The case as lines of text."""
    lines = [f"User's diagram (issue 33): 2-storey ss building + Bouc-Wen "
             f"damper, {result['duration']:g} s of ground motion, "
             f"{result['samples']} samples",
             f"  mrdamper.simulate ({result['backend']}, {result['solver']}):"
             f" {result['mrdamper s']:.3f} s (first run, compiling or "
             f"loading the cache: {result['mrdamper first run s']:.2f} s)",
             f"  input_output_response, default solver: "
             f"{result['input_output_response s']:.2f} s; speed ratio "
             f"{result['speed ratio']:.1f}x",
             f"  reference: input_output_response LSODA rtol 1e-8 "
             f"({result['input_output_response LSODA 1e-8 s']:.1f} s)"]
    for name in ("mrdamper", "input_output_response"):
        lines.append(f"  {name}: " + ", ".join(
            f"peak {key} {v['peak']:.6g} (rel. error {v['relative error']:.1e})"
            for key, v in result[name].items()))
    return "\n".join(lines)


if __name__ == "__main__":
    print(format_user_diagram(user_diagram_case()))
