import numpy as np
import pytest
from scipy.signal import savgol_filter

from surround_aug.selection.filters import _savgol


@pytest.mark.parametrize("length", [4, 7, 21, 40])
@pytest.mark.parametrize(("window", "poly", "deriv"), [(8, 2, 0), (15, 2, 1), (5, 2, 1), (5, 3, 2)])
def test_matrix_form_equals_scipy(length, window, poly, deriv):
    x = np.random.default_rng(length).normal(size=(6, length))
    w = min(window, length)
    expected = savgol_filter(x, w, min(poly, w - 1), deriv=deriv, delta=0.1, axis=-1)
    np.testing.assert_allclose(_savgol(x, window, poly, deriv, 0.1), expected, atol=1e-9, rtol=1e-9)
