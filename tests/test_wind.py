import numpy as np
import pytest

from windpath.errors import InvalidParameterError
from windpath.wind.field import WindField


def test_speed_and_direction_round_trip():
    w = WindField.from_speed_direction(np.array([[5.0, 10.0], [15.0, 7.0]]), np.array([[0.0, 90.0], [225.0, 359.0]]))
    np.testing.assert_allclose(w.speed_mps, [[5, 10], [15, 7]])
    np.testing.assert_allclose(w.direction_deg, [[0, 90], [225, 359]], atol=1e-9)
    assert w.u_mps[0, 1] == pytest.approx(10.0)  # toward the east: u > 0


def test_perturbation_shifts_speed_and_direction_by_zeta_sigma():
    w = WindField.uniform((3, 3), 10.0, 45.0, sigma_speed_mps=2.0, sigma_direction_deg=10.0)
    p = w.perturbed(-0.5)
    np.testing.assert_allclose(p.speed_mps, 9.0)
    np.testing.assert_allclose(p.direction_deg, 40.0)
    np.testing.assert_allclose(w.perturbed(0.0).u_mps, w.u_mps, atol=1e-12)


def test_perturbation_clips_speed_at_zero():
    w = WindField.uniform((2, 2), 1.0, 0.0, sigma_speed_mps=3.0)
    assert w.perturbed(-1.0).speed_mps.min() == 0.0


def test_cell_geometry():
    w = WindField.uniform((4, 5), 0.0, 0.0, cell_size_m=500.0)
    np.testing.assert_allclose(w.cell_centre_m((3, 2)), [1000.0, 1500.0])
    row, col = w.cell_of(1240.0, 1260.0)
    assert (int(row), int(col)) == (3, 2)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(u_mps=np.full((3, 3), np.nan), v_mps=np.zeros((3, 3))), "not finite"),
        (dict(u_mps=np.zeros((3, 3)), v_mps=np.zeros((3, 4))), "shape"),
        (dict(u_mps=np.zeros((3, 3)), v_mps=np.zeros((3, 3)), sigma_speed_mps=-1.0), "non-negative"),
        (dict(u_mps=np.zeros((3, 3)), v_mps=np.zeros((3, 3)), sigma_direction_deg=-5.0), "non-negative"),
        (dict(u_mps=np.zeros((3, 3)), v_mps=np.zeros((3, 3)), cell_size_m=0.0), "cell_size_m"),
        (dict(u_mps=np.zeros(3), v_mps=np.zeros(3)), "2-D"),
    ],
)
def test_invalid_fields_are_rejected_with_a_clear_message(kwargs, message):
    with pytest.raises(InvalidParameterError, match=message):
        WindField(**kwargs)
