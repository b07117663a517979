"""The Gauss-point cloud of a beam frame against the frame's own FEM and rigid kinematics."""

import numpy as np
from numpy.testing import assert_allclose

from spinevo.appendage.pointcloud import point_cloud
from spinevo.structure import seed_model


def _rigid_dofs(frame, v, w):
    """Beam DOFs of the rigid motion (translation v, small rotation w) of the frame's nodes."""
    d = np.zeros((frame.nodes.shape[0], 6))
    d[:, :3] = v + np.cross(w, frame.nodes)
    d[:, 3:] = w
    return d.ravel()


def test_points_follow_a_rigid_motion_exactly():
    """T d for a rigid translation + rotation moves every point by v + w x x (the Hermite shape
    functions and the section offsets reproduce rigid motion exactly: round-off, bound 1e-13)."""
    frame = seed_model("asymmetric").frame
    cloud = point_cloud(frame)
    v, w = np.array([0.3, -0.2, 0.5]), np.array([0.7, 0.1, -0.4])
    u = (cloud.T @ _rigid_dofs(frame, v, w)).reshape(-1, 3)
    assert_allclose(u, v + np.cross(w, cloud.positions), rtol=0, atol=1e-13)


def _rotary_inertia(frame):
    """The bending rotary inertia of the section (the Rayleigh term the Euler–Bernoulli element
    omits), assembled: per element rho int(y^2) dA int v'v' dx + rho int(z^2) dA int w'w' dx with the
    cubic Hermite v, w, i.e. rho I/(30 L) [36, 3L, -36, 3L; 3L, 4L^2, -3L, -L^2; ...] on
    (v1, thz1, v2, thz2) and, with theta_y = -w', the same on (w1, thy1, w2, thy2) with the signs
    (1, -1, 1, -1) (Przemieniecki, Theory of Matrix Structural Analysis, 1968, sec. 11.6)."""
    sec, rho = frame.section, frame.material.rho
    I_yy = sec.width ** 3 * sec.thickness / 12.0  # int y^2 dA: y along the width
    I_zz = sec.width * sec.thickness ** 3 / 12.0  # int z^2 dA
    n = frame.nodes.shape[0]
    out = np.zeros((6 * n, 6 * n))
    for (i, j), L, R in zip(frame.elements, frame.element_lengths(), frame.element_rotations()):
        g = np.array([[36, 3 * L, -36, 3 * L], [3 * L, 4 * L * L, -3 * L, -L * L],
                      [-36, -3 * L, 36, -3 * L], [3 * L, -L * L, -3 * L, 4 * L * L]]) / (30.0 * L)
        m = np.zeros((12, 12))
        m[np.ix_((1, 5, 7, 11), (1, 5, 7, 11))] += rho * I_yy * g
        sgn = np.array([1.0, -1.0, 1.0, -1.0])
        m[np.ix_((2, 4, 8, 10), (2, 4, 8, 10))] += rho * I_zz * g * np.outer(sgn, sgn)
        T = np.kron(np.eye(4), R)
        idx = np.r_[6 * i:6 * i + 6, 6 * j:6 * j + 6]
        out[np.ix_(idx, idx)] += T.T @ m @ T
    return out


def test_cloud_mass_is_the_consistent_mass_plus_the_section_rotary_inertia():
    """T^T diag(m) T against the frame's consistent mass: larger by exactly the bending rotary
    inertia of the section (4 x 2 x 2 Gauss points integrate the products of Hermite derivatives and
    the quadratic section moments exactly; agreement to round-off, bound 1e-12 of the largest entry),
    the same total mass, and a symmetric sparse product equal to the dense one."""
    frame = seed_model("asymmetric").frame
    cloud = point_cloud(frame)
    Mc = cloud.mass_matrix()
    _, M = frame.assemble()
    scale = np.abs(M).max()
    assert_allclose(Mc - M, _rotary_inertia(frame), rtol=0, atol=1e-12 * scale)
    assert np.abs(Mc - M).max() > 1e-6 * scale  # precondition: the rotary inertia is resolved
    assert_allclose(cloud.masses.sum(), frame.mass(), rtol=1e-13)
    dense = cloud.T.T @ (np.repeat(cloud.masses, 3)[:, None] * cloud.T)
    assert_allclose(Mc, 0.5 * (dense + dense.T), rtol=0, atol=1e-14 * scale)
