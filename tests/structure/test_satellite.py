"""Satellite description: bus + hinged appendages (spinevo.structure.satellite)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.errors import ParameterError
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure import seed_model
from spinevo.structure.satellite import Bus, JointLaw, seed_satellite


@pytest.mark.parametrize("name", ["asymmetric", "symmetric"])
def test_seed_split_conserves_mass_and_center(name):
    """Splitting the seed frame into bus + panels keeps its mass and CoM (element sets partition)."""
    s = seed_satellite(name)
    f = seed_model(name).frame
    assert_allclose(s.mass(), f.mass(), rtol=1e-13)  # sums of the same element masses
    assert_allclose(s.center_of_mass(), f.center_of_mass(), atol=1e-14)  # round-off, CoM at origin


@pytest.mark.parametrize("name", ["asymmetric", "symmetric"])
def test_seed_split_inertia_is_frame_inertia_plus_section_rotary(name):
    """inertia_B = Frame.inertia + the bending rotary inertia of the panel sections (documented)."""
    s = seed_satellite(name)
    f = seed_model(name).frame
    diff = s.inertia_B() - f.inertia()
    assert np.abs(diff).max() < 3e-4 * np.abs(f.inertia()).max()  # (b/L)^2/12 bound of the added term
    assert np.abs(diff).max() > 0.0


def test_principal_inertia_is_ascending_right_handed_and_diagonalises():
    s = seed_satellite("asymmetric")
    I, dcm_BS = s.principal_inertia()
    assert np.all(np.diff(I) > 0)
    assert_allclose(np.linalg.det(dcm_BS), 1.0, rtol=1e-12)  # proper rotation
    assert_allclose(dcm_BS @ s.inertia_B() @ dcm_BS.T, np.diag(I), atol=1e-12 * I[-1])  # eigh round-off


def test_digest_is_stable_and_sensitive_to_the_joint():
    a = seed_satellite("asymmetric", JointLaw(k=10.0))
    b = seed_satellite("asymmetric", JointLaw(k=10.0))
    c = seed_satellite("asymmetric", JointLaw(k=11.0))
    assert a.digest() == b.digest() != c.digest()


@pytest.mark.parametrize("kwargs", [dict(k=-1.0), dict(k=1.0, c=-0.1), dict(k=0.0), dict(k=float("nan"))])
def test_bad_joint_law_raises(kwargs):
    with pytest.raises(ParameterError):
        JointLaw(**kwargs)


def test_joint_law_with_bouc_wen_only_is_admissible():
    j = JointLaw(k=0.0, bouc_wen=BoucWen.seed(5.0, k=2.0, u_y=1e-3))
    assert_allclose(j.elastic_stiffness, 1.0)  # a k_bw = 0.5 * 2


def test_inadmissible_bouc_wen_raises():
    with pytest.raises(ParameterError):
        BoucWen(1.0, -1.0, 0.5)


@pytest.mark.parametrize("kwargs", [dict(mass=-1.0, inertia=np.eye(3)),
                                    dict(mass=1.0, inertia=np.diag([1.0, 1.0, 3.0])),
                                    dict(mass=1.0, inertia=np.eye(3), half_extents=(1, 1, 0))])
def test_bad_bus_raises(kwargs):
    with pytest.raises(ParameterError):
        Bus(**kwargs)


def test_zero_modes_raise():
    with pytest.raises(ParameterError):
        seed_satellite("asymmetric", n_modes=0)
