"""The thesis's misprints and the command line's answers to bad input, as
data the report shows (:mod:`reports.report`), so an installed package
holds them without a README beside it.

Both repeat a section of ``README.md`` in its markdown source (inline
`code` spans kept): :data:`MISPRINTS` the bullets of "Known misprints"
(each bullet joined into one line), :data:`BAD_INPUT_HEADER` and
:data:`BAD_INPUT` the table under "Bad input". ``tests/test_docs.py``
checks that the README and this module say the same; change both together.
"""

#: The bullets of README's "Known misprints" section, one line each
#: (markdown source); the corrected form is what is implemented.
MISPRINTS = (
    "Eq 2.2 prints `beta x |z|^n`; Bouc-Wen's model has `beta xdot |z|^n`. "
    "Taken literally z diverges.",
    "Eq 2.5 prints F = alpha z + c0 (xdot - ydot) + k0 (x - y) + k1 (x - y). "
    "By Eq 2.7 the first three terms equal c1 ydot; Spencer's form "
    "F = c1 ydot + k1 (x - x0) is implemented, with x0 = 0 (Table 3.1 gives "
    "none). A test checks the identity.",
    "Table 3.1 labels k0a, k0b in kN s/m; they are stiffnesses.",
    "Eq 3.1's second line prints `> Imin`; the clipping law needs `< Imin`. "
    "Section 3.2 swaps the names of the gains B and G relative to "
    "Section 3.6.",
)

#: The header row of README's "Bad input" table.
BAD_INPUT_HEADER = ("input", "answer (exit 2)")

#: The data rows of README's "Bad input" table: (input, answer), markdown
#: source. Every answer is exit status 2 and one line on stderr.
BAD_INPUT = (
    ("`simulate --model spencer`",
     "`argument --model: invalid choice: 'spencer' (choose from 'bw', "
     "'mbw')`"),
    ("`simulate --current -1` (or `nan`, `inf`, `two`)",
     "`argument --current: -1 is outside the allowed range: expected a "
     "finite number >= 0`"),
    ("`simulate --amplitude -0.1` (or `inf`)",
     "`argument --amplitude: ... expected a finite number >= 0`"),
    ("`simulate --omega 0` (or `-1`, `nan`)",
     "`argument --omega: ... expected a finite number > 0`"),
    ("`simulate --duration 0` (or `-5`, `inf`)",
     "`argument --duration: ... expected a finite number > 0`"),
    ("`track --waveform triangle`, or no `--waveform`",
     "`argument --waveform: invalid choice ...` / `the following arguments "
     "are required: --waveform`"),
    ("`track --gain-b nan` (or `--gain-g inf`, `--gain-b x`)",
     "`argument --gain-b: ... expected a finite number`"),
    ("`track --i-min 3 --i-max 1`",
     "`argument --i-min: parameter i_min = 3.0 is outside the allowed "
     "range: <= i_max = 1.0`"),
    ("`track --amplitude 0` (or `-950`), `--period 0` (or `-6`)",
     "`argument --amplitude: ... expected a finite number > 0`"),
    ("`track --duration 3`",
     "`argument --duration: parameter duration = 3.0 is outside the "
     "allowed range: > the desired force's period (6.28319 s), which the "
     "score skips`"),
    ("`track --model lugre`",
     "`argument --model: invalid choice ...`"),
    ("the same for `tune`",
     "the same lines"),
    ("`tune --global-points 0` (or `--local-evaluations -3`), "
     "`tune --seed -1` (or `1.5`)",
     "`argument --global-points: 0 is outside the allowed range: expected "
     "a whole number >= 1`"),
    ("`bench --repeat 0`, `bench --duration -1`",
     "`argument --repeat: ...`, `argument --duration: ...`"),
    ("`reproduce --out FILE` where FILE is a file",
     "`argument --out: FILE is a file; expected a folder (new or earlier "
     "output of reproduce)`"),
    ("`identify` with a bad CSV (missing column, non-numeric cell, time not "
     "increasing, too few rows, NaN)",
     "one line naming the row or column"),
    ("`simulate --params FILE` with a bad file",
     "one line naming the file and the key"),
    ("`identify --csv` without a column `i` (or `t`, `x`, `F`)",
     "`FILE: missing column 'i' (the header has t,x,F; needed: t,x,i,F, "
     "optionally xdot)`"),
    ("`identify --csv` with a cell `abc` (or empty, `nan`, `inf`)",
     "`FILE: row 5 (line 6), column 'x': 'abc' is not a number` "
     "(`... is not a finite number`)"),
    ("`identify --csv` with time not increasing, or not uniformly sampled",
     "`FILE: row 10 (line 11), column 't': time 0.008 does not increase "
     "(previous 0.008) ...` / `... time step ... differs from the trace's "
     "mean step ...`"),
    ("`identify --csv` with fewer than 50 rows",
     "`FILE: 10 data rows; identification needs at least 50`"),
    ("`identify --budget 0`",
     "`argument --budget: ... expected a finite number > 0`"),
    ("`simulate --params FILE` (or `track`) with a bad file",
     "`FILE: key 'params.k0a': parameter k0a = -1.0 is outside the allowed "
     "range: ...`, `FILE: key 'params.c1a': not a parameter of the bw "
     "model ...`, `FILE: key 'model': ...`, `FILE: not valid JSON at line 1 "
     "column 2`"),
    ("a parameter out of its physical range (Python API, parameter files)",
     "`parameter eta = -1 is outside the allowed range: a finite number > 0` "
     "(`mrdamper.validation.ParameterError`)"),
)
