"""Forensics of the thesis's numbers: named set-up hypotheses, each tested
against every thesis number the equations do not give, all at once.

The numbers (:func:`thesis_numbers`): Table 4.1's six peaks (0-5 A) and
Section 4.3's desired and actual peaks of the three tracking runs (the
square wave's 948 N printed once for both,
:data:`mrdamper.constants.thesis.ONE_NUMBER_FOR_TWO`).

A hypothesis (:class:`mrdamper.studies.hypotheses.Hypothesis`) is a story of what the Simulink set-up
would have had to be, told as a :class:`~mrdamper.studies.hypotheses.Setup`: overrides of the damper's
parameters and the excitation, of the desired force and Eq 3.1's limits,
the run's stop time, the solver, the filter's initial state and the way a
peak is read (:class:`~mrdamper.studies.hypotheses.Reading`). Its one or two values come from the story
or from one number chosen to set them (``chosen_from``, marked in the
residuals). Every hypothesis runs the project's own scenarios
(:data:`mrdamper.studies.scenarios.TABLE_4_1`,
:func:`mrdamper.studies.tracking.tracking_scenario`) through the engine
(:func:`mrdamper.engine.simulation.simulate`, the compiled backend by
default), so no model code is written here; its residual is taken on all the numbers
(:func:`residuals`), and :func:`forensics` ranks them.

Nothing here is adopted: the equations as written give the report's main
numbers; a hypothesis that brings numbers within 1 % that did not choose
it, where the equations do not, is reported as evidence (``explains``).

The hypotheses, their values and stories, are data in
:mod:`mrdamper.studies.hypotheses`.
"""

import time
from dataclasses import dataclass, replace
from math import pi

import numba
import numpy as np

from mrdamper.constants.thesis import (EXCITATION, ONE_NUMBER_FOR_TWO,
                                       TABLE_4_1_PEAK_N, TRACKING)
from mrdamper.engine.integrator import KERNEL
from mrdamper.engine.kernelcache import compiled_alone
from mrdamper.engine.restarts import SimulationError
from mrdamper.engine.runs import scenario_diagram
from mrdamper.engine.simulation import simulate
from mrdamper.studies import scenarios
from mrdamper.studies.hypotheses import hypotheses
from mrdamper.studies.numbers import rounded
from mrdamper.studies.tracking import tracking_scenario

#: A thesis number counts as met within this relative deviation.
WITHIN = 0.01

#: A hypothesis that puts a Table 4.1 row more than this factor off the
#: thesis's is rejected on Table 4.1 alone: its loop runs are not made
#: (forces of tens of kN drive Eq 3.1 into sliding modes that take many
#: seconds to fail), and its tracking numbers count as unmet.
REJECT_FACTOR = 10.0


@dataclass(frozen=True)
class ThesisNumber:
    """A number the thesis prints, ``key`` naming it in the residuals;
    ``shared`` says where one printed number stands for two."""
    key: str
    label: str
    thesis: float
    shared: str | None = None


def thesis_numbers():
    """Every number the study tests: Table 4.1 (0-5 A), then per tracking
    waveform its desired and actual peaks (Section 4.3)."""
    numbers = [ThesisNumber(f"table_4_1/{c}A", f"Table 4.1, {c} A", v)
               for c, v in TABLE_4_1_PEAK_N.items()]
    for waveform, entry in TRACKING.items():
        shared = ONE_NUMBER_FOR_TWO.get(waveform, ())
        for kind in ("desired", "actual"):
            numbers.append(ThesisNumber(
                f"tracking/{waveform}/{kind}",
                f"Fig {entry['figure']} {waveform}, {kind} peak",
                entry[f"{kind}_peak_N"],
                shared=("one printed number for both peaks"
                        if f"{kind}_peak_N" in shared else None)))
    return numbers


def table_run(current, setup, name=None):
    """Table 4.1's run at ``current`` (A) under ``setup``
    (:data:`mrdamper.studies.scenarios.TABLE_4_1`)."""
    base = scenarios.TABLE_4_1[current]
    return replace(base, name=name or base.name,
                   params={**base.params, **setup.damper},
                   duration=setup.duration,
                   solver=setup.solver or base.solver, backend=setup.backend)


def tracking_run(waveform, setup, name=None):
    """Section 4.3's run of ``waveform`` under ``setup``
    (:func:`mrdamper.studies.tracking.tracking_scenario`, its desired force
    of the excitation's period unless ``setup.loop`` says otherwise)."""
    damper = dict(setup.damper)
    omega = damper.pop("omega", EXCITATION["omega"])
    loop = dict(setup.loop)
    phase = loop.pop("phase", None)
    scenario = tracking_scenario(waveform, omega=omega, damper_params=damper,
                                 duration=setup.duration, name=name,
                                 backend=setup.backend, **loop)
    if phase is not None:
        scenario = replace(scenario, params={**scenario.params,
                                             "Fc_phase": phase})
    if setup.solver is not None:
        scenario = replace(scenario, solver=setup.solver)
    return scenario


#: Most step ends a run's :class:`StepEnds` holds (a 10 s run of the
#: stiff hysteresis takes about 3,000 steps at rtol 1e-3).
MAX_STEP_ENDS = 1_000_000


@numba.njit(cache=True, error_model="numpy")
def _keep_step_end(t_a, row, config, acc):
    """The compiled observer's kernel: ``acc[0]`` counts the steps,
    ``acc[1:]`` holds their end times ``row[0]`` (a count past the room
    marks an overflow)."""
    n = int(acc[0])
    if n + 1 < acc.size:
        acc[n + 1] = row[0]
    acc[0] = n + 1


# compiled now, once however many processes import this at once
_keep_step_end = compiled_alone(_keep_step_end, KERNEL)


class StepEnds:
    """An observer of a run's accepted steps
    (:func:`mrdamper.engine.simulation.simulate`'s ``observer``, either
    backend): where each step ends, :meth:`times`."""
    kernel = _keep_step_end

    def __init__(self, room=MAX_STEP_ENDS):
        self.config = np.zeros(1)
        self.acc = np.zeros(room + 1)
        self.ends = []

    def begin(self, backend, solver, labels):
        self.acc[0] = 0.0
        self.ends = []

    def steps(self, start, stop, values):
        self.ends.append(np.array(stop, dtype=float))

    def times(self):
        """The step end times, in time order."""
        if self.ends:
            return np.concatenate(self.ends)
        count = int(self.acc[0])
        if count + 1 > self.acc.size:
            raise ValueError(f"{count} steps, more than the "
                             f"{self.acc.size - 1} a StepEnds holds")
        return self.acc[1:count + 1].copy()


def start_state(system, current):
    """The state from rest (z = 0) but for the filter's u, at ``current``."""
    state = np.zeros(system.nstates)
    for k, label in enumerate(system.state_labels):
        if label.endswith("current_filter_u"):
            state[k] = current
    return state


def simulated(scenario, setup):
    """(response, step end times or None) of ``scenario`` under
    ``setup``'s initial state and reading."""
    system = scenario_diagram(scenario)
    start = None
    if setup.u_start:
        current = (scenario.inputs["i"] if scenario.waveform is None
                   else scenario.params["i_max"])
        start = start_state(system, current)
    observer = StepEnds() if setup.reading.at_steps else None
    response = simulate(system, scenario, initial_state=start,
                        observer=observer)
    ends = None if observer is None else observer.times()
    return response, ends


def read_peaks(response, ends, scenario, reading, signals):
    """The largest value of each of ``signals`` over ``reading``'s window
    and displacement range, on the output grid or at ``ends`` (the step
    end times, values linearly interpolated from the grid)."""
    t = response.time
    values = {s: response.outputs[s] for s in (*signals, "x")}
    if reading.at_steps:
        values = {s: np.interp(ends, t, v) for s, v in values.items()}
        t = ends
    period = 2 * pi / scenario.params.get("omega", EXCITATION["omega"])
    start, end = {"run": (0.0, scenario.duration),
                  "first_period": (0.0, period),
                  "last_period": (scenario.duration - period,
                                  scenario.duration)}[reading.window]
    keep = (t >= start - 1e-9) & (t <= end + 1e-9)
    if reading.x_range is not None:
        low, high = reading.x_range
        keep &= (values["x"] >= low) & (values["x"] <= high)
    if not keep.any():
        raise ValueError(f"scenario {scenario.name!r}: no output time in "
                         f"the {reading.window} window t in [{start:g}, "
                         f"{end:g}] s" + (f" with x in {reading.x_range} m"
                                          if reading.x_range else ""))
    return {s: float(np.max(values[s][keep])) for s in signals}


def evaluate(hypothesis, cache=None, backend=None):
    """The value of every :func:`thesis_numbers` key under ``hypothesis``
    (None where its run diverged or was not made), the runs made once per
    :meth:`mrdamper.studies.hypotheses.Setup.run_key` in ``cache``, on
    ``backend`` where the hypothesis names none; and what failed, in
    words."""
    cache = {} if cache is None else cache
    setup = hypothesis.setup
    if setup.backend is None and backend is not None:
        setup = replace(setup, backend=backend)
    values, failures = {}, []

    def peaks(row, scenario, signals):
        key = (row, setup.run_key())
        if key not in cache:
            try:
                cache[key] = simulated(scenario, setup)
            except SimulationError as err:
                cache[key] = err
        found = cache[key]
        if isinstance(found, SimulationError):
            failures.append(f"{row}: {found}")
            return {s: None for s in signals}
        return read_peaks(*found, scenario, setup.reading, signals)

    for current in TABLE_4_1_PEAK_N:
        name = f"forensics/{hypothesis.key}/table_4_1/{current}A"
        values[f"table_4_1/{current}A"] = peaks(
            f"table_4_1/{current}A", table_run(current, setup, name),
            ("F",))["F"]
    ratios = [(f"table_4_1/{c}A", values[f"table_4_1/{c}A"] / thesis)
              for c, thesis in TABLE_4_1_PEAK_N.items()
              if values[f"table_4_1/{c}A"] is not None]
    off = [(k, r) for k, r in ratios
           if not 1 / REJECT_FACTOR <= r <= REJECT_FACTOR]
    if off:
        k, r = max(off, key=lambda kr: abs(np.log(kr[1])))
        failures.append(f"rejected on Table 4.1: {k} is {r:.3g} times the "
                        f"thesis's; the loop runs are not made")
        for waveform in TRACKING:
            values[f"tracking/{waveform}/desired"] = None
            values[f"tracking/{waveform}/actual"] = None
        return values, failures
    for waveform in TRACKING:
        name = f"forensics/{hypothesis.key}/tracking/{waveform}"
        found = peaks(f"tracking/{waveform}",
                      tracking_run(waveform, setup, name), ("Fc", "F"))
        values[f"tracking/{waveform}/desired"] = found["Fc"]
        values[f"tracking/{waveform}/actual"] = found["F"]
    return values, failures


def _rms_pct(deviations):
    if not deviations:
        return None
    if any(d is None for d in deviations):
        return None
    return 100 * float(np.sqrt(np.mean(np.square(deviations))))


def residuals(values, chosen_from=(), baseline=None):
    """The residual of a hypothesis's ``values`` on every thesis number.

    Returns a dict: ``numbers`` (per number: thesis, ours, deviation in %,
    whether it chose a value, ``within`` 1 %), ``rms_pct`` (RMS relative
    deviation over all numbers, %; None if a run diverged),
    ``within_1pct`` (how many within 1 %), ``held_out_rms_pct`` (RMS over
    the numbers that chose nothing) and ``explains`` (the numbers that
    chose nothing, within 1 % here and not under ``baseline``'s values)."""
    rows, deviations, held_out, explains = [], [], [], []
    for number in thesis_numbers():
        ours = values[number.key]
        deviation = None if ours is None else ours / number.thesis - 1
        within = deviation is not None and abs(deviation) <= WITHIN
        chose = number.key in chosen_from
        rows.append({"key": number.key, "thesis": number.thesis,
                     "ours": None if ours is None else rounded(ours),
                     "deviation_pct": (None if deviation is None
                                       else rounded(100 * deviation, 2)),
                     "chose": chose, "within": within})
        deviations.append(deviation)
        if not chose:
            held_out.append(deviation)
            before = None if baseline is None else baseline[number.key]
            met_before = (before is not None
                          and abs(before / number.thesis - 1) <= WITHIN)
            if within and not met_before:
                explains.append(number.key)
    rms, rest = _rms_pct(deviations), _rms_pct(held_out)
    table = _rms_pct([d for r, d in zip(rows, deviations)
                      if r["key"].startswith("table_4_1/")])
    loop = _rms_pct([d for r, d in zip(rows, deviations)
                     if r["key"].startswith("tracking/")])
    return {"numbers": rows,
            "rms_pct": None if rms is None else rounded(rms, 2),
            "table_4_1_rms_pct": None if table is None else rounded(table, 2),
            "tracking_rms_pct": None if loop is None else rounded(loop, 2),
            "within_1pct": sum(r["within"] for r in rows),
            "held_out_rms_pct": None if rest is None else rounded(rest, 2),
            "explains": explains}


def _rank_key(row):
    """By the RMS over all numbers; those without one after, by their
    Table 4.1 RMS."""
    table = row["table_4_1_rms_pct"]
    return (row["rms_pct"] is None, row["rms_pct"] or 0.0,
            table is None, table or 0.0, -row["within_1pct"])


def forensics(keys=None, stream=None, backend=None):
    """Test the hypotheses (all, or those named by ``keys``; the equations
    as written are always run, as the baseline of ``explains``) on every
    thesis number, and rank them by the RMS relative deviation over all
    numbers (diverged last), on ``backend`` (None: the default) where a
    hypothesis names none; with ``stream``, one line of what it cost.

    Returns
    -------
    dict
        ``numbers`` (the :func:`thesis_numbers`), ``hypotheses`` (ranked:
        key, family, story, parameters, chosen_from, the
        :func:`residuals`, ``rank``, ``failed``: the first run that
        diverged, or why the loop was not run), ``runs`` (how many
        simulations were made).

    Raises
    ------
    ValueError
        For a key that names no hypothesis.
    """
    every = {h.key: h for h in hypotheses()}
    if keys is not None:
        unknown = [k for k in keys if k not in every]
        if unknown:
            raise ValueError(f"no hypothesis {', '.join(map(repr, unknown))}"
                             f"; the hypotheses: {', '.join(every)}")
    chosen = list(every) if keys is None else list(
        dict.fromkeys(["equations", *keys]))
    started = time.perf_counter()
    cache = {}
    evaluated = {k: evaluate(every[k], cache, backend) for k in chosen}
    baseline = evaluated["equations"][0]
    rows = []
    for key in chosen:
        h = every[key]
        values, failures = evaluated[key]
        rows.append({"key": key, "family": h.family, "story": h.story,
                     "parameters": h.parameters,
                     "chosen_from": list(h.chosen_from),
                     **residuals(values, h.chosen_from, baseline),
                     "failed": failures[0] if failures else None})
    rows.sort(key=_rank_key)
    for rank, row in enumerate(rows, 1):
        row["rank"] = rank
    if stream is not None:
        print(f"forensics: {len(rows)} hypotheses, {len(cache)} runs in "
              f"{time.perf_counter() - started:.1f} s", file=stream,
              flush=True)
    return {"numbers": [{"key": n.key, "label": n.label,
                         "thesis": n.thesis, "shared": n.shared}
                        for n in thesis_numbers()],
            "within_pct": 100 * WITHIN, "hypotheses": rows,
            "runs": len(cache)}

