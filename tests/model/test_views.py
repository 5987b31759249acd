"""views.c_view: the C-ordered buffer views the generated accessors return."""

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError

from airship_gym.model.views import c_view


@njit
def _views(buf, o):
    return c_view(buf, o, (2, 3)), c_view(buf, o + 6, (4,)), c_view(buf, o, (1, 2, 3))


@njit
def _write(buf):
    v = c_view(buf, 2, (2, 2))
    v[1, 0] = -1.0


def test_views_are_c_ordered_windows_of_the_buffer():
    buf = np.arange(20.0)
    a, b, c = _views(buf, 3)
    np.testing.assert_array_equal(a, buf[3:9].reshape(2, 3))
    np.testing.assert_array_equal(b, buf[9:13])
    np.testing.assert_array_equal(c, buf[3:9].reshape(1, 2, 3))
    assert a.flags.c_contiguous and np.shares_memory(a, buf)
    _write(buf)
    assert buf[4] == -1.0          # row 1, column 0 of the 2 x 2 view at offset 2


def test_refuses_what_is_not_a_flat_c_buffer():
    @njit
    def on_2d(buf):
        return c_view(buf, 0, (2,))

    with pytest.raises(TypingError):
        on_2d(np.zeros((2, 2)))
    with pytest.raises(TypingError):
        on_2d(np.zeros(8)[::2])            # a strided (non-contiguous) buffer
