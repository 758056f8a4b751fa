"""``mrdamper bench --outputs``: what a command costs besides its
integration, measured on the runs the commands make.

- **Writing.** The 200 s force-tracking run of ``track --waveform sine``
  (200,001 rows: its time and outputs) written as the plain CSV
  (:func:`mrdamper.files.staging.csv_rows`, ``%.10g``) and as the SDI CSV
  (:func:`mrdamper.files.exports.write_sdi_csv`), in MB/s of file, beside
  ``numpy.savetxt`` writing the same CSV, the writer they replaced.
- **Scoring.** The time of :func:`mrdamper.studies.tracking.tracking_score`
  and :func:`mrdamper.studies.tracking.trace_of` against the scoring run's
  own (:func:`mrdamper.engine.runs.run`), for the sine and the square
  desired force.
- **Ride metrics.** A ride's metrics are integrated over the solver's
  steps (:mod:`mrdamper.studies.runstatistics`): the same ride run
  without an observer, with its integrals carried as states of the
  integration (:mod:`mrdamper.engine.quadrature`, the compiled backend's
  way) and with every step sampled (the Python backend's way), the
  differences against the plain run.
- **Sweep points.** A sweep point's figures
  (:func:`mrdamper.pipelines.characterisation.cycle_figures`) against the
  point's run.
- **The command line.** ``mrdamper track --waveform sine`` in a new
  process, with and without ``--csv``, on each backend, for a short and a
  long run (:data:`COMMAND_DURATIONS_S`): the difference over the
  difference in simulated time is what a simulated second costs through
  the command line, start-up cancelled; a warm ``--duration 1`` run is the
  start-up. Beside it the integration alone: the same run's scenario
  integrated by the hand-written compiled right-hand side of
  :mod:`mrdamper.bench.reference` in the compiled integrator (its solver,
  restarts and output times; nothing located), and by the compiled
  backend's ``simulate``.

Each time is the median of ``repeat`` runs, on whatever else the machine
is doing: figures to read, not to assert.
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mrdamper.bench.suite import median_time

#: The runs measured: the tracking run's length (s), the ride's (s).
TRACK_DURATION_S = 200.0
RIDE_DURATION_S = 20.0

#: ``track``'s short and long runs (s) by backend: the Python backend's
#: long one shorter, as it is several times slower.
COMMAND_DURATIONS_S = {"compiled": (10.0, 200.0), "python": (10.0, 60.0)}


def write_rates(response, folder, repeat):
    """MB/s of the plain CSV, the SDI CSV, the Rerun recording (as
    ``track --rrd`` writes it,
    :class:`mrdamper.reports.traces.stream.RunStream`) and
    ``numpy.savetxt`` writing ``response``'s time and outputs into
    ``folder``."""
    from mrdamper.reports.traces.stream import RunStream
    from mrdamper.files.exports import write_sdi_csv
    from mrdamper.files.staging import csv_rows
    columns = ["t", *response.output_labels]
    rows = np.column_stack([response.time, *response.outputs])
    plain, sdi, numpy, rrd = (Path(folder) / n for n in
                              ("plain.csv", "sdi.csv", "savetxt.csv",
                               "run.rrd"))

    def write_rrd():
        with RunStream(str(rrd), "run") as stream:
            stream.log(response)

    def write_plain():
        with csv_rows(plain, columns) as write:
            write(rows)

    def write_savetxt():
        with open(numpy, "w", encoding="utf-8", newline="") as stream:
            stream.write(",".join(columns) + "\n")
            np.savetxt(stream, rows, delimiter=",", fmt="%.10g")

    rates = {}
    for name, path, write in (
            ("csv", plain, write_plain),
            ("sdi_csv", sdi, lambda: write_sdi_csv(sdi, ("run", response))),
            ("rrd", rrd, write_rrd),
            ("savetxt", numpy, write_savetxt)):
        seconds = median_time(write, repeat)[0]
        size = os.path.getsize(path)
        rates[name] = {"seconds": seconds, "mb": size / 1e6,
                       "mb_per_s": size / 1e6 / seconds}
    rates["csv_equals_savetxt"] = plain.read_bytes() == numpy.read_bytes()
    return rates


def scoring_costs(repeat, duration=TRACK_DURATION_S):
    """Per desired force (sine, square): the scoring run's time, the
    score's and the trace's, and their sum as a fraction of the run's;
    and the sine run, for :func:`write_rates`."""
    from mrdamper.engine.runs import run
    from mrdamper.studies.tracking import (scoring_run, trace_of,
                                           tracking_scenario, tracking_score)
    costs, sine = {}, None
    for waveform in ("sine", "square"):
        scored = scoring_run(tracking_scenario(waveform, duration=duration))
        run(scoring_run(tracking_scenario(waveform, duration=1.0)))  # warm
        run_s, _, response = median_time(lambda: run(scored), repeat)
        score_s = median_time(lambda: tracking_score(response, scored),
                               repeat)[0]
        trace_s, _, trace = median_time(lambda: trace_of(response, scored),
                                         repeat)
        costs[waveform] = {"run_s": run_s, "score_s": score_s,
                           "trace_s": trace_s,
                           "fraction": (score_s + trace_s) / run_s}
        if waveform == "sine":
            sine = trace
    return costs, sine


def ride_metric_cost(repeat, duration=RIDE_DURATION_S):
    """A skyhook ride on road C on the compiled backend, run without and
    with its metrics' observer (:func:`mrdamper.studies.suspension.
    ride_statistics`), its integrals carried as states
    (:mod:`mrdamper.engine.quadrature`) and, beside it, observed step by
    step as the Python backend observes (every step sampled): the three
    times (medians, interleaved), the observers' shares, the share of the
    steps the carried run sampled, and the largest relative difference
    of the two observers' metrics."""
    from mrdamper.studies.roads import Road
    from mrdamper.studies.runstatistics import RunStatistics
    from mrdamper.studies.suspension import (Ride, metrics_of,
                                             ride_statistics, simulate_ride)
    ride = Ride(Road(kind="random", road_class="C", speed=20.0, seed=0,
                     duration=duration), controller="skyhook",
                backend="compiled", name="ride")
    diagram = ride.diagram()

    def statistics(carried):
        made = ride_statistics(ride, diagram)
        if carried:
            return made
        return RunStatistics(made.signals, made.window_start, made.weighted,
                             made.below, carried=False)

    def run(carried=None):
        observer = None if carried is None else statistics(carried)
        start = time.perf_counter()
        for _ in simulate_ride(ride, rows=50_000, diagram=diagram,
                               statistics=observer):
            pass
        return time.perf_counter() - start, observer

    times = {"plain": [], "carried": [], "stepwise": []}
    found = {}
    for _ in range(repeat + 1):                  # the first one warms
        for name, carried in (("plain", None), ("carried", True),
                              ("stepwise", False)):
            seconds, observer = run(carried)
            times[name].append(seconds)
            found[name] = observer
    plain_s, observed_s, stepwise_s = (float(np.median(times[k][1:]))
                                       for k in times)
    carried, stepwise = metrics_of(ride, found["carried"]), metrics_of(
        ride, found["stepwise"])
    return {"duration_s": duration, "plain_s": plain_s,
            "observed_s": observed_s, "stepwise_s": stepwise_s,
            "fraction": (observed_s - plain_s) / plain_s,
            "stepwise_fraction": (stepwise_s - plain_s) / plain_s,
            "sampled": found["carried"].acc[7] / found["carried"].steps_seen,
            "difference": max(abs(carried[k] / stepwise[k] - 1)
                              for k in carried)}


def sweep_point_cost(repeat):
    """One sweep point (2 A, 2 Hz, 10 mm, compiled): its run's time and
    its figures' (:func:`mrdamper.pipelines.characterisation.
    cycle_figures`)."""
    from mrdamper.engine.runs import run
    from mrdamper.engine.simulation import signal_values
    from mrdamper.pipelines.characterisation import (SAMPLES_PER_PERIOD,
                                                     cycle_figures, grid)
    point = grid("bw", [2.0], [2.0], [0.01], backend="compiled")[0]
    scenario = point.scenario()
    run(scenario)                                                # warm
    run_s, _, response = median_time(lambda: run(scenario), repeat)
    last = slice(-(SAMPLES_PER_PERIOD + 1), None)
    x, xdot, force = (signal_values(response, s)[last]
                      for s in ("x", "xdot", "F"))
    figures_s = median_time(lambda: cycle_figures(
        x, xdot, force, scenario.params["omega"], point.amplitude),
        repeat)[0]
    return {"run_s": run_s, "figures_s": figures_s,
            "fraction": figures_s / run_s}


def command_seconds(backend, duration, csv=None):
    """Wall time (s) of ``mrdamper track --waveform sine`` in a new
    process, writing ``csv`` if given."""
    command = [sys.executable, "-m", "mrdamper.cli", "track", "--waveform",
               "sine", "--duration", f"{duration:g}", "--backend", backend]
    if csv is not None:
        command += ["--csv", str(csv)]
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    return time.perf_counter() - start


def integration_per_second(duration):
    """Seconds per simulated second of the long compiled ``track`` run's
    integration alone: by the hand-written compiled reference, and by
    ``simulate`` on the compiled backend (outputs included)."""
    from mrdamper.bench.reference import integrate_reference, reference
    from mrdamper.engine.runs import scenario_diagram
    from mrdamper.engine.simulation import simulate
    from mrdamper.studies.tracking import scoring_run, tracking_scenario
    scenario = scoring_run(tracking_scenario("sine", duration=duration,
                                             backend="compiled"))
    diagram = scenario_diagram(scenario)
    rhs, p = reference("closed_loop", {**diagram.params, **scenario.params},
                       scenario)
    integrate_reference(rhs, p, diagram, scenario, diagram.nstates)  # warm
    simulate(diagram, scenario, backend="compiled")
    reference_s = median_time(lambda: integrate_reference(
        rhs, p, diagram, scenario, diagram.nstates), 3)[0]
    simulate_s = median_time(
        lambda: simulate(diagram, scenario, backend="compiled"), 3)[0]
    return {"reference": reference_s / scenario.duration,
            "simulate": simulate_s / scenario.duration}


def command_line_costs(repeat):
    """Per backend and output (``"none"``, ``"csv"``): seconds per
    simulated second through ``track`` (:func:`command_seconds`), and the
    warm start-up; the integration alone beside them
    (:func:`integration_per_second`)."""
    costs = {}
    with tempfile.TemporaryDirectory(prefix="mrdamper-bench-") as folder:
        csv = Path(folder) / "track.csv"
        for backend, (short, long) in COMMAND_DURATIONS_S.items():
            command_seconds(backend, 1.0)                    # caches warm
            costs[backend] = {"startup_s": median_time(
                lambda: command_seconds(backend, 1.0), repeat)[0]}
            for output, path in (("none", None), ("csv", csv)):
                a, b = (median_time(lambda d=d: command_seconds(
                    backend, d, path), repeat)[0] for d in (short, long))
                costs[backend][output] = (b - a) / (long - short)
    costs["integration"] = integration_per_second(
        COMMAND_DURATIONS_S["compiled"][1])
    return costs


def output_case(repeat=3):
    """Every figure of the module's docstring, as a dict."""
    scoring, trace = scoring_costs(repeat)
    with tempfile.TemporaryDirectory(prefix="mrdamper-bench-") as folder:
        writing = write_rates(trace, folder, repeat)
    return {"writing": writing, "scoring": scoring,
            "ride_metrics": ride_metric_cost(repeat),
            "sweep_point": sweep_point_cost(repeat),
            "command_line": command_line_costs(repeat)}


def format_outputs(result):
    """The figures of :func:`output_case` as text."""
    w = result["writing"]
    lines = [f"outputs: track --waveform sine, {TRACK_DURATION_S:g} s "
             f"({w['csv']['mb']:.1f} MB of CSV)"]
    for name, label in (("csv", "--csv (%.10g)"),
                        ("sdi_csv", "--sdi-csv (shortest)"),
                        ("rrd", "--rrd (Rerun)"),
                        ("savetxt", "numpy.savetxt (%.10g)")):
        lines.append(f"  {label:24s} {w[name]['mb_per_s']:7.1f} MB/s "
                     f"({w[name]['seconds']:.3f} s)")
    lines.append("  --csv is numpy.savetxt's text byte for byte: "
                 + ("yes" if w["csv_equals_savetxt"] else "NO"))
    for waveform, c in result["scoring"].items():
        lines.append(f"  score + trace, {waveform:6s}  "
                     f"{1e3 * (c['score_s'] + c['trace_s']):6.1f} ms for a "
                     f"{c['run_s']:.3f} s run: {100 * c['fraction']:.1f} %")
    r = result["ride_metrics"]
    lines.append(f"  ride metrics (skyhook, road C, {r['duration_s']:g} s): "
                 f"{r['observed_s']:.3f} s with the integrals carried as "
                 f"states, {r['plain_s']:.3f} s plain: "
                 f"{100 * r['fraction']:.0f} % more ({100 * r['sampled']:.1f}"
                 f" % of the steps sampled); every step sampled "
                 f"{r['stepwise_s']:.3f} s, "
                 f"{100 * r['stepwise_fraction']:.0f} % more; the two agree "
                 f"to {r['difference']:.1e}")
    s = result["sweep_point"]
    lines.append(f"  sweep point figures  {1e3 * s['figures_s']:6.2f} ms for "
                 f"a {1e3 * s['run_s']:.1f} ms run: "
                 f"{100 * s['fraction']:.1f} %")
    c = result["command_line"]
    ref = c["integration"]["reference"]
    lines.append(f"command line: track --waveform sine, ms per simulated "
                 f"second (long run minus short, {COMMAND_DURATIONS_S}); "
                 f"the integration alone: hand-written compiled reference "
                 f"{1e3 * ref:.2f}, compiled simulate "
                 f"{1e3 * c['integration']['simulate']:.2f}")
    for backend in COMMAND_DURATIONS_S:
        b = c[backend]
        lines.append(f"  {backend:8s} no output {1e3 * b['none']:7.2f} "
                     f"({b['none'] / ref:5.2f}x the reference), --csv "
                     f"{1e3 * b['csv']:7.2f} ({b['csv'] / ref:5.2f}x); "
                     f"start-up (--duration 1) {b['startup_s']:.2f} s")
    lines.append(f"  python over compiled, --csv: "
                 f"{c['python']['csv'] / c['compiled']['csv']:.1f}x")
    return "\n".join(lines)
