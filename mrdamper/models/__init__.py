"""The damper models beside the thesis's two, one module each: a
:class:`mrdamper.models.description.DamperModel` named ``MODEL``. Every
part of the project that names such a model asks :func:`registry`; a new
model is a new module here (and its block in :mod:`mrdamper.blocks`)."""

import functools
import importlib
import pkgutil

#: Modules of the package that describe no model.
NOT_MODELS = ("description",)


@functools.cache
def registry():
    """Every model of the package, key -> DamperModel, in the order of
    their fits in the measured study (:attr:`DamperModel.fit_rank`)."""
    found = []
    for info in pkgutil.iter_modules(__path__):
        if info.name in NOT_MODELS:
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        found.append(module.MODEL)
    return {m.key: m for m in sorted(found, key=lambda m: m.fit_rank)}


def builder(path):
    """The function ``"module:function"`` names (a block's builder)."""
    module, _, name = path.partition(":")
    return getattr(importlib.import_module(module), name)
