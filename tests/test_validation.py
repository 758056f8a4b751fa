"""Parameter validation: physical ranges, one exception type."""

import math

import pytest
from hypothesis import given, strategies as st

from mrdamper.constants.thesis import BOUC_WEN, MODIFIED_BOUC_WEN
from mrdamper.constants.validation import ParameterError, validate_params


@pytest.mark.parametrize("table", [BOUC_WEN, MODIFIED_BOUC_WEN])
def test_table_3_1_is_valid(table):
    assert validate_params(dict(table)) == dict(table)


BAD = [
    ("eta", 0.0), ("eta", -100.0), ("n", 0.5), ("A", 0.0), ("A", -1.0),
    ("c0a", -1.0), ("alpha_b", -0.1), ("k0a", -1e-3), ("omega", 0.0),
    ("X", -1.0), ("eta", math.nan), ("A", math.inf), ("c0b", "fast"),
]


@pytest.mark.parametrize("name, value", BAD)
def test_out_of_range_names_the_parameter_and_range(name, value):
    params = dict(BOUC_WEN, X=1.0, omega=1.0)
    params[name] = value
    with pytest.raises(ParameterError) as err:
        validate_params(params)
    assert err.value.name == name
    assert name in str(err.value) and "allowed range" in str(err.value)


def test_beta_plus_gamma_must_be_positive():
    with pytest.raises(ParameterError, match="beta \\+ gamma"):
        validate_params(dict(BOUC_WEN, beta=-141.0, gamma=100.0))
    validate_params(dict(BOUC_WEN, beta=-100.0, gamma=141.0))   # allowed


def test_current_limits_must_be_ordered():
    with pytest.raises(ParameterError, match="i_min"):
        validate_params({"i_min": 3.0, "i_max": 1.0})


@given(st.floats(1e-3, 1e4), st.floats(1, 4), st.floats(1e-3, 1e4))
def test_every_value_in_range_passes(eta, n, A):
    validate_params(dict(BOUC_WEN, eta=eta, n=n, A=A))
