"""Every exception of the package crosses a process boundary whole (pickle), attributes included."""

from __future__ import annotations

import pickle

import pytest

import stiffness_pin as sp
from stiffness_pin.errors import (
    ConvergenceError,
    SingularConfigurationError,
    UnstableEquilibriumError,
)
from stiffness_pin.studies.errors import ZeroCoefficientError


@pytest.mark.parametrize("error", [
    SingularConfigurationError("the Jacobian is singular", float("inf"), 1e8),
    ConvergenceError("Newton did not converge", iterations=50, residual=3e-4),
    UnstableEquilibriumError("the arm buckles", -2.5),
    ZeroCoefficientError("a_2 is zero", 1, 0.0),
    sp.InvalidInputError("q must be a vector of length 6"),
])
def test_errors_pickle_with_their_attributes(error):
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error) and str(back) == str(error)
    assert vars(back) == vars(error)
