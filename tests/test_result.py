"""Result: derived time series, CF attributes, netCDF round trip, reproducible files, chunk stacking.

The trajectories here come from ``conftest.synthetic_evolve``, an independent scipy (DOP853)
integration of Euler's equations with the energy sink and a viscous law P_d = κ θ², so the
Result layer is tested without the project's integrator.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from conftest import I_TEST, FakeScenario, synthetic_result
from numpy.testing import assert_allclose

from spinevo.result import REGIME_CODES, VOLATILE_KEYS, Result, _jsonable, derived_dataset, load_chunks, stack
from spinevo.rigid.euler import kinetic_energy
from spinevo.run.assembly import solver_settings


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
    assert back.provenance["solver_settings"] == _jsonable(solver_settings(FakeScenario()))
    assert back.provenance["solver_settings"]["rtol"] == 1e-10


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


def test_chunk_files_are_netcdf3_and_a_resumed_stack_writes_the_same_bytes(result, tmp_path):
    """Chunk files (``save(chunk=True)``) are netCDF-3, read back identical (non-ASCII message
    included); a stack of such chunks, saved as the run's result, is byte-identical to the whole
    saved directly, although netCDF-3 returns the coordinates in another order."""
    ds = result.dataset
    message = "reached t_end → nutation 5°, ψ ok"
    parts = [Result(ds.isel(time=slice(0, 15)), "ok", message, result.provenance),
             Result(ds.isel(time=slice(14, None)).isel(time=slice(1, None)), "ok", message, result.provenance)]
    for k, p in enumerate(parts):
        path = p.save(tmp_path / "chunks" / f"chunk_{k:05d}.nc", chunk=True)
        assert path.read_bytes()[:3] == b"CDF"
        back = Result.load(path)
        xr.testing.assert_identical(back.dataset, p.dataset)
        assert back.message == message
    resumed, whole = load_chunks(tmp_path / "chunks"), stack(parts)  # from the files; in memory
    assert list(resumed.dataset.coords) != list(whole.dataset.coords)  # the order the test is about
    assert resumed.save(tmp_path / "resumed.nc").read_bytes() == whole.save(tmp_path / "whole.nc").read_bytes()
    xr.testing.assert_identical(Result.load(tmp_path / "resumed.nc").dataset, ds)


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
