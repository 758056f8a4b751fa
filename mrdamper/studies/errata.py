"""The thesis's misprints, as data the report shows
(:mod:`mrdamper.reports.report`),
so an installed package holds them without the docs beside it.

:data:`MISPRINTS` repeats the bullets of "Known misprints" in
``docs/errata.md`` in their markdown source (inline `code` spans kept, each
bullet joined into one line); ``tests/test_docs.py`` checks that the page and
this module say the same; change both together. The command line's answers
to bad input are the table of ``docs/bad-input.md`` alone, which the report
links.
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
