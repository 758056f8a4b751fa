"""Parameter files: ``{"model": "bw", "params": {...}}``, as ``mrdamper
identify --out`` writes them and ``simulate --params`` and ``track
--params`` read them back."""

import json

from mrdamper.errors import InputError
from mrdamper.thesis import TABLE_3_1
from mrdamper.validation import ParameterError, validate_params


class ParamsFileError(InputError):
    """A parameter file that cannot be read back; the message names the
    file and the key."""



def read_params(path, model=None):
    """Read a parameter file ``{"model": "bw", "params": {...}}`` (as
    ``mrdamper identify --out`` writes it; other keys are ignored).

    Parameters
    ----------
    path : str or path
    model : str, optional
        The model the caller expects; the file must name the same one.

    Returns
    -------
    model : str
    params : dict
        The file's parameters (a subset of the model's Table 3.1 column;
        the rest keep Table 3.1's values), checked with
        :func:`mrdamper.validation.validate_params` together with those.

    Raises
    ------
    ParamsFileError
        One line naming the file and the key at fault.
    """
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as err:
        raise ParamsFileError(f"{path}: cannot be read: "
                              f"{err.strerror or err}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        where = (f" at line {err.lineno} column {err.colno}"
                 if isinstance(err, json.JSONDecodeError) else "")
        raise ParamsFileError(f"{path}: not valid JSON{where}") from None
    if not isinstance(data, dict):
        raise ParamsFileError(f"{path}: expected an object with the keys "
                              f"'model' and 'params'")
    found = data.get("model")
    if found not in TABLE_3_1:
        raise ParamsFileError(f"{path}: key 'model': {found!r} is not one of "
                              f"{', '.join(sorted(TABLE_3_1))}")
    if model is not None and found != model:
        raise ParamsFileError(f"{path}: key 'model': the file is for {found!r},"
                              f" not {model!r}")
    params = data.get("params")
    if not isinstance(params, dict):
        raise ParamsFileError(f"{path}: key 'params': expected an object of "
                              f"parameter values")
    table = TABLE_3_1[found]
    for name, value in params.items():
        if name not in table:
            raise ParamsFileError(
                f"{path}: key 'params.{name}': not a parameter of the "
                f"{found} model (expected some of {', '.join(table)})")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamsFileError(f"{path}: key 'params.{name}': {value!r} "
                                  f"is not a number")
    try:
        validate_params({**table, **params})
    except ParameterError as err:
        key = (f"params.{err.name}" if err.name in table
               else "params (beta, gamma)")
        raise ParamsFileError(f"{path}: key '{key}': {err}") from None
    return found, {k: float(v) for k, v in params.items()}


