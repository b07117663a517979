"""Result: derived time series, CF attributes, netCDF round trip, reproducible files, chunk stacking.

The trajectories here come from :func:`synthetic_evolve`, an independent scipy (DOP853)
integration of Euler's equations with the DESIGN §6 energy sink and a viscous law
P_d = κ θ², written in this file so the Result layer is tested without the project's integrator.
Other test modules of the runner engineer import it from here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from spinevo.result import REGIME_CODES, VOLATILE_KEYS, Result, derived_dataset, load_chunks, stack
from spinevo.rigid.euler import angular_momentum_B, kinetic_energy, nutation_angle
from spinevo.rotations import quat_to_dcm

I_TEST = np.array([600.0, 800.0, 1000.0])  # kg m^2, triaxial, satisfies the triangle inequality
KAPPA = 0.3  # W rad^-2: this LAM tumbler crosses the separatrix and reaches I_d > 0.99 I_max in 400 s


def _quat_rate(q, w):
    """q̇ = ½ q ⊗ (0, ω_B) for the scalar-first q_BN (Schaub & Junkins 2018 eq. 3.104)."""
    return 0.5 * np.array([-q[1:] @ w, *(q[0] * w + np.cross(q[1:], w))])


def _sink_rhs(t, y, I_B, kappa, major):
    """Euler + kinematics + energy sink; plain numpy (the checked library functions are slower)."""
    omega, q = y[:3], y[3:7]
    H_B = I_B * omega
    H2 = H_B @ H_B
    theta = np.arccos(min(1.0, abs(H_B[major]) / np.sqrt(H2)))
    P = kappa * theta**2
    denom = (omega @ omega) * H2 - (H_B @ omega) ** 2
    tau = -(P / denom) * (omega * H2 - H_B * (H_B @ omega)) if denom > 1e-300 else np.zeros(3)
    delta = np.cross(tau, H_B) / H2
    omega_dot = (np.cross(H_B, omega) + tau) / I_B
    return np.concatenate([omega_dot, _quat_rate(q, omega + delta), [P]])


def synthetic_evolve(omega0_B, q0_BN, I_B, law, t_end, settings, *, t_save=None, external_torque=None):
    """Stand-in with the contract of ``spinevo.evolve.evolve`` (``law`` = κ in W/rad^2)."""
    I_B = np.asarray(I_B, dtype=float)
    t_save = np.linspace(0.0, t_end, 11) if t_save is None else np.asarray(t_save, dtype=float)
    y0 = np.concatenate([omega0_B, q0_BN, [0.0]])
    sol = solve_ivp(_sink_rhs, (0.0, t_end), y0, method="DOP853", t_eval=t_save, rtol=1e-10,
                    atol=1e-12, args=(I_B, float(law), int(np.argmax(I_B))))
    omega, q = sol.y[:3].T, sol.y[3:7].T
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    theta = nutation_angle(omega, I_B)
    H_N = np.einsum("nji,nj->ni", quat_to_dcm(q), angular_momentum_B(omega, I_B))
    return SimpleNamespace(t=sol.t, omega_BN_B=omega, q_BN=q, P_d=float(law) * theta**2,
                           E_diss=sol.y[7], H_N=H_N, status="ok" if sol.success else "error",
                           message=sol.message, stats={"n_steps": int(sol.nfev), "wall_s": 0.123})


@dataclass(frozen=True)
class FakeScenario:
    """Duck-typed stand-in for ``spinevo.scenario.Scenario`` (the attributes the runner reads)."""

    name: str = "synthetic"
    digest: str = "0" * 64
    I_B: tuple = tuple(I_TEST)
    omega0: tuple = (0.5, 0.05, 0.3)
    t_end: float = 400.0
    n_save: int = 41
    kappa: float = KAPPA
    epoch_utc: str | None = "2014-06-01T00:00:00Z"
    source_file: str | None = None
    output: dict = field(default_factory=dict)

    def initial_state(self):
        return np.array(self.omega0), np.array([1.0, 0.0, 0.0, 0.0])

    def save_times(self):
        return np.linspace(0.0, self.t_end, self.n_save)

    def dissipation_law(self):
        return self.kappa

    def solver_settings(self):
        return {"method": "synthetic-dop853", "rtol": 1e-10}


def synthetic_result(n: int = 41, t_end: float = 400.0) -> Result:
    sc = FakeScenario(t_end=t_end, n_save=n)
    omega0, q0 = sc.initial_state()
    traj = synthetic_evolve(omega0, q0, I_TEST, KAPPA, t_end, None, t_save=sc.save_times())
    return Result.from_trajectory(traj, I_TEST, scenario=sc)


@pytest.fixture(scope="module")
def result():
    return synthetic_result()


def test_every_variable_has_units_and_long_name(result):
    """CF style: each data variable and the time coordinate carry units and long_name."""
    ds = result.to_dataset()
    for name in list(ds.data_vars) + ["time"]:
        assert "units" in ds[name].attrs, name
        assert "long_name" in ds[name].attrs, name
    assert ds["time"].attrs["units"] == "s"
    assert ds["omega_BN_B"].attrs["units"] == "rad s-1"
    assert ds["H_N"].attrs["units"] == "N m s"
    assert ds.attrs["scenario_digest"] == "0" * 64
    assert ds.attrs["epoch_utc"] == "2014-06-01T00:00:00Z"


def test_derived_energy_matches_state(result):
    """T stored in the dataset is ½ Σ I_i ω_i² of the stored ω (independent evaluation)."""
    ds = result.dataset
    w = ds["omega_BN_B"].values
    assert_allclose(ds["T"].values, 0.5 * np.sum(I_TEST * w**2, axis=1), rtol=1e-14)  # same formula, round-off only


def test_regime_codes_follow_flag_attributes(result):
    """The regime flag_meanings list the REGIME_CODES names in code order."""
    attrs = result.dataset["regime"].attrs
    assert attrs["flag_meanings"].split() == list(REGIME_CODES)
    assert set(np.unique(result.dataset["regime"].values)) <= set(REGIME_CODES.values())


def test_netcdf_round_trip_is_identical(result, tmp_path):
    """Values, dims, coords and attributes survive save/load; status and provenance come back."""
    path = result.save(tmp_path / "r.nc")
    back = Result.load(path)
    xr.testing.assert_identical(result.dataset, back.dataset)
    assert back.status == result.status
    assert back.provenance["scenario_digest"] == result.provenance["scenario_digest"]
    assert back.provenance["solver_settings"] == {"method": "synthetic-dop853", "rtol": 1e-10}


def test_volatile_provenance_stays_out_of_the_file(result, tmp_path):
    """created_utc / wall_s go to the side file, so re-saving with other values gives equal bytes."""
    a = Result(result.dataset, result.status, result.message,
               {**result.provenance, "created_utc": "2026-01-01T00:00:00Z", "wall_s": 1.0})
    b = Result(result.dataset, result.status, result.message,
               {**result.provenance, "created_utc": "2027-01-01T00:00:00Z", "wall_s": 9.0})
    pa, pb = a.save(tmp_path / "a.nc"), b.save(tmp_path / "b.nc")
    assert pa.read_bytes() == pb.read_bytes()
    assert Result.load(pb).provenance["created_utc"] == "2027-01-01T00:00:00Z"
    for key in VOLATILE_KEYS:
        assert key not in a.to_dataset().attrs["provenance"]


def test_stacked_chunks_equal_the_whole(result, tmp_path):
    """Splitting a dataset in time and stacking the pieces (via files) restores it exactly."""
    ds = result.dataset
    parts = [Result(ds.isel(time=slice(0, 15)), "ok", "", result.provenance),
             Result(ds.isel(time=slice(15, None)), "ok", "", result.provenance)]
    for k, p in enumerate(parts):
        p.save(tmp_path / f"chunk_{k:05d}.nc")
    xr.testing.assert_identical(stack(parts).dataset, ds)
    xr.testing.assert_identical(load_chunks(tmp_path).dataset, ds)


def test_derived_dataset_rejects_nothing_silently():
    """A zero spin is not a state: the rigid-body functions refuse it with a ParameterError."""
    from spinevo.errors import ParameterError

    with pytest.raises(ParameterError):
        derived_dataset([0.0], np.zeros((1, 3)), [[1.0, 0, 0, 0]], [0.0], [0.0], np.zeros((1, 3)), I_TEST)


def test_synthetic_run_closes_the_ledger(result):
    """Precondition check of the test integrator: T(0) − T(t) = E_diss(t) to ~solver tolerance."""
    T = result.dataset["T"].values
    # rtol = 1e-10 per step over ~10^3 steps; 1e-8 of T(0) leaves a wide margin for accumulation
    assert_allclose(T[0] - T, result.dataset["E_diss"].values, atol=1e-8 * T[0])
    assert T[-1] < 0.99 * T[0]  # the sink actually removed energy (the test is not vacuous)


def test_kinetic_energy_helper_agrees(result):
    """spinevo.rigid.euler.kinetic_energy and the stored T agree exactly (same definition)."""
    ds = result.dataset
    assert_allclose(kinetic_energy(ds["omega_BN_B"].values, I_TEST), ds["T"].values, rtol=0)
