"""Characterisation maps: the damper run at every point of a grid of
currents, frequencies and amplitudes, as a damper engineer characterises
an MR damper (the thesis's "future work": "using different amount of
current and frequency").

Each point simulates x = X sin(2 pi f t) at a constant current for a
number of periods, from rest, and measures on the last period
(:func:`cycle_figures`): the peak and minimum force, the energy dissipated
per cycle (the area of the force-displacement loop, the integral of
F xdot dt over the period), the equivalent viscous damping
E / (pi omega X^2) (the linear damper that dissipates as much) and the
force at the largest velocity (the period's end, x = 0, xdot = X omega).

The output rate is :data:`SAMPLES_PER_PERIOD` samples per period at every
frequency, so the period's quarter points (the velocity reversals, at
samples 250 and 750) and its end are samples, and the energy's Simpson
panels (of two intervals each) join at the reversals, where the force's
slope jumps.

A sweep (:func:`run_sweep`) writes each point to its own file under
``DIR/points/`` as soon as it is done (atomically), then, once every point
is there, the summary files from those files alone: a sweep killed and
started again computes only the missing points, and its summary files are
the same bytes as an uninterrupted run's, on any executor.

NumPy is imported inside the functions, so that the command line's help
(which reads :data:`DEFAULT_CYCLES`) imports no numerical library.
"""

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

from mrdamper.studies.progress import Progress


#: Output samples per period of the excitation, at every frequency.
SAMPLES_PER_PERIOD = 1000
#: Periods simulated per point by default; the last is measured.
DEFAULT_CYCLES = 5

#: The columns of ``sweep.csv`` and ``sweep.parquet``, in order.
COLUMNS = ("model", "params", "current_A", "frequency_Hz", "amplitude_m",
           "peak_force_N", "min_force_N", "energy_per_cycle_J",
           "equivalent_damping_N_s_per_m", "force_at_peak_velocity_N")
FIGURES = COLUMNS[5:]


@dataclass(frozen=True)
class Point:
    """One point of a sweep (data, sent to worker processes).

    ``params`` are the damper's parameter overrides as sorted (name,
    value) pairs, ``params_name`` what the output calls them (a file's
    name, or ``Table 3.1``), ``backend`` the backend that runs it (not part
    of its :meth:`key`: both backends give the same result, so a resumed
    sweep keeps what either computed).
    """
    model: str
    current: float
    frequency: float
    amplitude: float
    cycles: int = DEFAULT_CYCLES
    params: tuple = ()
    params_name: str = "Table 3.1"
    backend: str | None = None

    def scenario(self):
        """The run: the model's own Sine Wave with X and omega = 2 pi f,
        the current constant, ``cycles`` periods, from rest."""
        from mrdamper.engine.simulation import Scenario
        omega = 2 * math.pi * self.frequency
        return Scenario(
            f"sweep/{self.model}/{self.current:g}A/{self.frequency:g}Hz/"
            f"{self.amplitude:g}m", model=self.model,
            inputs={"i": self.current}, duration=self.cycles / self.frequency,
            samples_per_second=SAMPLES_PER_PERIOD * self.frequency,
            params={**dict(self.params), "X": self.amplitude,
                    "omega": omega}, backend=self.backend)

    def key(self):
        """The point's file name: a digest of everything that sets its
        result."""
        text = json.dumps([self.model, repr(self.current),
                           repr(self.frequency), repr(self.amplitude),
                           self.cycles, [[k, repr(v)] for k, v in
                                         self.params]])
        return hashlib.sha256(text.encode()).hexdigest()[:24]


def cycle_figures(x, xdot, force, omega, amplitude):
    """The figures of one period sampled at ``SAMPLES_PER_PERIOD + 1``
    times, the last at x = 0, xdot = X omega.

    Returns
    -------
    dict
        ``peak_force_N``, ``min_force_N``, ``energy_per_cycle_J`` (the
        integral of F xdot dt over the period by Simpson's rule),
        ``equivalent_damping_N_s_per_m`` (E / (pi omega X^2)),
        ``force_at_peak_velocity_N``.
    """
    import numpy as np
    from scipy.integrate import simpson
    dt = 2 * math.pi / omega / (len(force) - 1)
    energy = float(simpson(force * xdot, dx=dt))
    return {"peak_force_N": float(np.max(force)),
            "min_force_N": float(np.min(force)),
            "energy_per_cycle_J": energy,
            "equivalent_damping_N_s_per_m":
                energy / (math.pi * omega * amplitude ** 2),
            "force_at_peak_velocity_N": float(force[-1])}


def measure(point):
    """Simulate ``point`` (in a worker); returns (its CSV row as a dict,
    its last cycle: t, x, xdot, F from the cycle's start)."""
    import numpy as np
    from mrdamper.engine.runs import run
    from mrdamper.engine.simulation import signal_values
    scenario = point.scenario()
    response = run(scenario)
    last = slice(-(SAMPLES_PER_PERIOD + 1), None)
    t = response.time[last]
    x, xdot, force = (signal_values(response, s)[last]
                      for s in ("x", "xdot", "F"))
    row = {"model": point.model, "params": point.params_name,
           "current_A": point.current, "frequency_Hz": point.frequency,
           "amplitude_m": point.amplitude,
           **cycle_figures(x, xdot, force, scenario.params["omega"],
                           point.amplitude)}
    return row, np.vstack([t - t[0], x, xdot, force])


def grid(model, currents, frequencies, amplitudes, cycles=DEFAULT_CYCLES,
         params=None, params_name="Table 3.1", backend=None):
    """The points of a sweep, in the order the summary lists them:
    current, then frequency, then amplitude."""
    pairs = tuple(sorted((params or {}).items()))
    return [Point(model, float(i), float(f), float(X), int(cycles), pairs,
                  params_name, backend)
            for i in currents for f in frequencies for X in amplitudes]


def point_path(out_dir, point):
    return Path(out_dir) / "points" / f"{point.key()}.npz"


def save_point(path, row, cycle):
    """One point's file, written to a temporary name and renamed."""
    import numpy as np
    from mrdamper.files.staging import atomic_path
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as handle:
            np.savez(handle, row=np.array(json.dumps(row)), cycle=cycle)


def load_point(path):
    """(row, cycle) of a point's file, or None if it is missing or
    unreadable (a file cut short by a kill is never renamed in, but a
    damaged one is computed again)."""
    import numpy as np
    try:
        with np.load(path) as data:
            return json.loads(str(data["row"])), np.array(data["cycle"])
    except (OSError, ValueError, KeyError):
        return None


def run_sweep(points, out_dir, executor, stream):
    """Compute the points of ``points`` not yet in ``out_dir/points/`` on
    ``executor``, saving each as it arrives; returns every point's (row,
    cycle) in the order of ``points``."""
    from concurrent.futures import as_completed
    done = {}
    for point in points:
        found = load_point(point_path(out_dir, point))
        if found is not None:
            done[point] = found
    missing = [p for p in dict.fromkeys(points) if p not in done]
    progress = Progress("sweep", len(set(points)), "points", stream,
                        done=len(done))
    if done:
        print(f"sweep: {len(done)} of {len(set(points))} points already in "
              f"{Path(out_dir) / 'points'}, computing the other "
              f"{len(missing)}", file=stream, flush=True)
    futures = {executor.submit(measure, point): point for point in missing}
    try:
        for future in as_completed(futures):
            point = futures[future]
            row, cycle = future.result()
            save_point(point_path(out_dir, point), row, cycle)
            done[point] = (row, cycle)
            progress.advance()
    finally:
        for future in futures:
            future.cancel()
    return [done[p] for p in points]


def csv_text(rows):
    """``sweep.csv``: a header of :data:`COLUMNS` and one row per point,
    numbers in their shortest exact form."""
    lines = [",".join(COLUMNS)]
    for row in rows:
        lines.append(",".join(repr(row[c]) if isinstance(row[c], float)
                              else str(row[c]) for c in COLUMNS))
    return "\n".join(lines) + "\n"


def write_parquet(path, rows):
    """``sweep.parquet``: the same table (pyarrow), written atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    from mrdamper.files.staging import atomic_path
    table = pa.table({c: [row[c] for row in rows] for c in COLUMNS})
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)


def write_outputs(out_dir, points, results, title):
    """The summary files of a sweep: ``sweep.csv``, ``sweep.parquet``,
    ``figures/`` and ``sweep.rrd``, each written atomically."""
    from mrdamper.files.staging import write_text
    out_dir = Path(out_dir)
    rows = [row for row, _ in results]
    write_text(out_dir / "sweep.csv", csv_text(rows))
    write_parquet(out_dir / "sweep.parquet", rows)
    from mrdamper.reports.sweep import write_sweep_figures, write_sweep_traces
    write_sweep_figures(out_dir / "figures", rows,
                        [cycle for _, cycle in results])
    write_sweep_traces(out_dir / "sweep.rrd", points, results, title)
    return rows
