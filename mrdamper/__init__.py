"""Reproduction of Sanusi's thesis "Modeling and Force Tracking Control of
Bouc-Wen MR Damper Model" as python-control block diagrams.

``mrdamper.simulate(sys, T, U, X0, params, ...)`` simulates any
python-control system as ``control.input_output_response`` does, on the
engine (:func:`mrdamper.engine.responses.simulate`); ``mrdamper.traces``
and ``mrdamper.plot`` log and draw any response, ``mrdamper.fmu`` writes
a diagram as a native FMU (:mod:`mrdamper.api`).
Each is imported when first used, so ``import mrdamper`` stays light.
"""

__version__ = "0.1.0"

#: The names ``import mrdamper`` offers and the module each comes from,
#: imported on first use, so that ``import mrdamper`` stays light:
#: ``simulate`` (:mod:`mrdamper.engine.responses`), ``traces``, ``plot``
#: and ``fmu`` (:mod:`mrdamper.api`).
_LAZY = {"simulate": "mrdamper.engine.responses",
         "traces": "mrdamper.api", "plot": "mrdamper.api",
         "fmu": "mrdamper.api"}


def __getattr__(name):
    if name in _LAZY:
        from importlib import import_module
        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'mrdamper' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_LAZY))
