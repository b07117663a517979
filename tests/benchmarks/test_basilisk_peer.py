"""The optional Basilisk peer benchmark (spinevo/benchmarks/_basilisk_peer.py).

Without Basilisk the benchmark prints one skip line; with it, Basilisk's hub + hinged panel is
the reference's system: its t = 0 energy and angular momentum equal the reference's to rounding
(the check that its frame conventions, as mapped by ``basilisk_panel``, are the ones assumed).
"""

import sys

import numpy as np
import pytest

from spinevo.benchmarks import _basilisk_peer as peer
from spinevo.errors import SpinevoError


def test_skip_message_when_basilisk_is_absent(monkeypatch, capsys):
    """``import Basilisk`` fails (None in sys.modules): one line, nothing run, peer_rows refuses."""
    monkeypatch.setitem(sys.modules, "Basilisk", None)
    assert not peer.basilisk_available()
    assert peer.print_peer(quick=True) is None
    assert capsys.readouterr().out == "Basilisk peer skipped: bsk is not installed (pip install bsk)\n"
    with pytest.raises(SpinevoError, match="bsk is not installed"):
        peer.peer_rows(quick=True)


@pytest.fixture(scope="module")
def href():
    module = peer.load_reference()
    if module is None:
        pytest.skip("tests/flexible/hinged_reference.py is not in this tree")
    return module


def test_basilisk_panel_places_the_reference_panel(href):
    """Basilisk's S frame from ``basilisk_panel``: a proper rotation whose s_2 is the hinge axis and
    whose centre of mass r_HB - d s_1 is the reference panel's; the inertia is the reference's
    rotated into S (exact arithmetic on 0/±1 entries: 1e-15)."""
    p = href.issue_case(k=0.5, c=1.0).panels[0]
    b = peer.basilisk_panel(p)
    C = b["dcm_HB"]
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(C) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(C[1], p.axes[0], atol=1e-15)
    np.testing.assert_allclose(b["r_HB_B"] - b["d"] * C[0], p.com, atol=1e-15)
    np.testing.assert_allclose(C.T @ b["IPntS_S"] @ C, p.inertia, atol=1e-15 * np.abs(p.inertia).max())
    with pytest.raises(SpinevoError, match="panel.axes"):
        peer.basilisk_panel(href.issue_case(axes=("y", "z")).panels[0])


def test_local_case_equals_the_reference_case(href):
    """The fallback bodies (no reference file) are issue_case's, number for number."""
    ref, loc = href.issue_case(k=0.5, c=1.0), peer.local_case(0.5, 1.0)
    np.testing.assert_array_equal(loc.hub_inertia, ref.hub_inertia)
    assert loc.hub_mass == ref.hub_mass
    for name in ("mass", "inertia", "com", "hinge_point", "axes", "k", "c"):
        np.testing.assert_array_equal(getattr(loc.panels[0], name), getattr(ref.panels[0], name))


@pytest.mark.slow
@pytest.mark.parametrize("theta0,theta_dot0", [(0.5, 0.0), (0.5, 0.03), (-0.8, -0.05)])
def test_basilisk_t0_invariants_equal_the_reference(href, theta0, theta_dot0):
    """E(0) = totRotEnergy + totOrbEnergy and H_N(0) = totRotAngMomPntC_N equal the reference's
    kinetic + spring energy and H about the system centre of mass, to 1e-12 relative (same state,
    rounding only: measured 0 and ~1e-16). A mirrored hinge angle (the sign convention wrong)
    moves both by far more than that, so the check does see the conventions."""
    pytest.importorskip("Basilisk")
    case = peer.PeerCase(theta0=theta0, theta_dot0=theta_dot0)
    system = href.issue_case(k=case.k, c=case.c)
    dE, dH = peer._check_conventions(href, system, case)
    assert dE <= 1e-12 and dH <= 1e-12
    mirrored = peer.run_basilisk(system, peer.PeerCase(theta0=-theta0, theta_dot0=-theta_dot0), 0.1, t_end=0.0)
    E0 = href.kinetic_energy(system, [theta0], case.omega0_B, [theta_dot0]) + href.spring_energy(system, [theta0])
    H0 = href.angular_momentum_B(system, [theta0], case.omega0_B, [theta_dot0])
    assert abs(mirrored.E[0] - E0) / E0 > 1e-6 or np.linalg.norm(mirrored.H_N[0] - H0) / np.linalg.norm(H0) > 1e-6


def test_reference_absent_is_reported_as_none(monkeypatch, tmp_path):
    """An installed package without tests/: load_reference gives None (the accuracy columns are
    then skipped), never an import error."""
    monkeypatch.setattr(peer, "_REFERENCE_PATH", tmp_path / "hinged_reference.py")
    assert peer.load_reference() is None


@pytest.mark.slow
def test_basilisk_t0_invariants_equal_spinevos_without_the_reference():
    """The fallback check (no reference file): Basilisk's E(0) and |H_N(0)| on local_case equal
    spinevo's finite-hinge model of the same bodies to 1e-12 (same state; spinevo's own t = 0
    energy equals the reference's to 1e-12 in tests/flexible/test_flexible_vs_reference.py)."""
    pytest.importorskip("Basilisk")
    case = peer.PeerCase()
    dE, dH = peer._check_conventions_spinevo(peer.local_case(case.k, case.c), case, peer._spinevo_model(case))
    assert dE <= 1e-12 and dH <= 1e-12
