"""The project's errors cross a process pool as themselves: a worker of
``reproduce``'s pool (or of a user's) that raises one must hand its caller
that error, with its message and fields, not a ``BrokenProcessPool``
(an exception whose ``__init__`` takes other arguments than its message
cannot be unpickled by default)."""

import importlib
import inspect
import pickle
import pkgutil
from concurrent.futures import ProcessPoolExecutor

import pytest

import mrdamper
from mrdamper.constants.validation import ParameterError, validate_params
from mrdamper.engine.boundsystem import LeafError
from mrdamper.engine.fastpath import AlgebraicLoopError
from mrdamper.engine.interconnects import LayoutError
from mrdamper.engine.restarts import Chattering

MADE = [ParameterError("eta", -1.0, "a finite number > 0"),
        LeafError("building.floor", "its output gave NaN"),
        AlgebraicLoopError("loop", [["a", "b"]]),
        LayoutError("no connect_map"),
        Chattering("chatters at 1 s", "controller.u", 100, 1e-3, 1.0)]


@pytest.mark.parametrize("error", MADE, ids=lambda e: type(e).__name__)
def test_an_error_round_trips_through_pickle(error):
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error) and str(back) == str(error)
    assert vars(back) == vars(error)


def _own_errors():
    """Every exception class the package defines."""
    found = set()
    for info in pkgutil.walk_packages(mrdamper.__path__, "mrdamper."):
        if ".__main__" in info.name:
            continue
        module = importlib.import_module(info.name)
        for _, value in vars(module).items():
            if (inspect.isclass(value) and issubclass(value, BaseException)
                    and value.__module__ == info.name):
                found.add(value)
    return found


def test_every_error_with_its_own_arguments_says_how_it_is_pickled():
    """A new error class whose ``__init__`` takes other arguments cannot
    be left out: it defines ``__reduce__`` (and is in MADE above)."""
    custom = {e for e in _own_errors() if "__init__" in vars(e)}
    missing = {e.__qualname__ for e in custom if "__reduce__" not in vars(e)}
    assert not missing
    assert {type(e) for e in MADE} >= custom


def _bad_filter_rate():
    validate_params({"eta": -1.0})


def test_a_workers_parameter_error_reaches_its_caller():
    with ProcessPoolExecutor(1) as pool:
        with pytest.raises(ParameterError, match="eta = -1.0") as raised:
            pool.submit(_bad_filter_rate).result()
    assert raised.value.name == "eta" and raised.value.value == -1.0
