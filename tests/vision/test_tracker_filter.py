"""vision.tracker.LinearKalman gives filterpy's KalmanFilter floats, bit for bit."""

import numpy as np
import pytest
from filterpy.common import Q_discrete_white_noise
from filterpy.kalman import KalmanFilter

from vision.tracker import LinearKalman, white_acceleration_q


@pytest.mark.parametrize("dt_s", [1.0 / 60.0, 1.0 / 30.0, 0.1, 1.7])
@pytest.mark.parametrize("var", [0.25, 9.0, 1e-4])
def test_white_acceleration_q_is_filterpys(dt_s, var):
    assert np.array_equal(white_acceleration_q(dt_s, var),
                          Q_discrete_white_noise(dim=2, dt=dt_s, var=var))


def test_filter_matches_filterpy_for_thousands_of_steps():
    rng = np.random.default_rng(7)
    n, m = 6, 3
    f = np.eye(n)
    f[0, 2] = f[1, 3] = f[4, 5] = 1.0 / 60.0
    q = np.zeros((n, n))
    for p, v in ((0, 2), (1, 3), (4, 5)):
        q[np.ix_([p, v], [p, v])] = white_acceleration_q(1.0 / 60.0, 4.0)
    h = np.zeros((m, n))
    h[0, 0] = h[1, 1] = h[2, 4] = 1.0
    r = np.diag([1e-6, 1e-6, 3e-4])
    x0 = rng.normal(size=(n, 1))
    p0 = np.diag(rng.uniform(0.01, 1.0, n))
    ours = LinearKalman(x0.copy(), p0.copy(), h.copy(), r.copy())
    ref = KalmanFilter(dim_x=n, dim_z=m)
    ref.x, ref.P, ref.H, ref.R = x0.copy(), p0.copy(), h.copy(), r.copy()
    for k in range(3000):
        ours.predict(F=f, Q=q)
        ref.predict(F=f, Q=q)
        if k % 5 != 4:  # some frames coast
            z = rng.normal(size=(m, 1))
            ours.update(z)
            ref.update(z)
        assert np.array_equal(ours.x, ref.x) and np.array_equal(ours.P, ref.P), k
    assert np.abs(ours.x).max() > 0.1  # the state moved: the comparison compared something


def test_inconsistent_shapes_are_refused():
    with pytest.raises(ValueError, match="inconsistent shapes"):
        LinearKalman(np.zeros((3, 1)), np.eye(2), np.eye(3), np.eye(3))
