"""rocketsim.montecarlo: reproducible by seed and by run index, on any executor."""

import concurrent.futures
import multiprocessing
import pickle

import numpy as np
import pytest

import rocketsim

RUNS = 4
FAST = dict(runs=RUNS, seed=7, fidelity="point-mass")


def assert_same(a, b):
    assert list(a) == list(b)
    for k in a:
        if k == "failure":
            assert list(a[k]) == list(b[k])
        else:
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)


@pytest.fixture(scope="module")
def local():
    return rocketsim.montecarlo(**FAST)


def test_the_columns_are_those_of_runs_csv(local):
    cols = list(local)
    assert cols[0] == "run" and cols[-1] == "failure"
    assert "engines.core_1.thrust_scale" in cols and "environment.wind.speed_m_s" in cols
    for c in ("cutoff_time_s", "iip_lat_deg", "iip_lon_deg", "max_q_pa"):
        assert c in cols
    assert local["run"].dtype == np.int64
    np.testing.assert_array_equal(local["run"], np.arange(RUNS))
    for c in cols[1:-1]:
        assert local[c].dtype == np.float64 and local[c].shape == (RUNS,), c
    assert local["failure"].dtype.kind == "U" and list(local["failure"]) == [""] * RUNS
    # The draws are dispersed about the nominal, the results are reached.
    thrust = local["engines.core_1.thrust_scale"]
    assert len(set(thrust)) == RUNS and np.all(np.abs(thrust - 1.0) < 0.06)
    wind = local["environment.wind.speed_m_s"]
    assert np.all((wind >= 0.0) & (wind <= 20.0))
    assert np.all(np.isfinite(local["cutoff_time_s"])) and np.all(np.isfinite(local["iip_lat_deg"]))
    assert np.std(local["cutoff_time_s"]) > 0.0


def test_the_same_seed_gives_the_same_rows_and_another_seed_others(local):
    assert_same(rocketsim.montecarlo(**FAST), local)
    other = rocketsim.montecarlo(**{**FAST, "seed": 8})
    assert not np.array_equal(other["cutoff_time_s"], local["cutoff_time_s"])


def test_run_k_is_the_same_in_a_smaller_campaign(local):
    small = rocketsim.montecarlo(**{**FAST, "runs": 2})
    head = {k: v[:2] for k, v in local.items()}
    assert_same(small, head)
    assert len(rocketsim.montecarlo(**{**FAST, "runs": 0})["run"]) == 0


def test_a_thread_pool_gives_the_rows_of_the_local_run(local, monkeypatch):
    from rocketsim import campaign

    built = []
    real = campaign._Campaign

    def counting(*args):
        built.append(args)
        return real(*args)

    monkeypatch.setattr(campaign, "_CACHE", {})
    monkeypatch.setattr(campaign, "_Campaign", counting)
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
        assert_same(rocketsim.montecarlo(**FAST, executor=ex), local)
        # The campaign is built once in this process, not once per run.
        assert len(built) == 1 and len(campaign._CACHE) == 1
        assert_same(rocketsim.montecarlo(**FAST, executor=ex), local)
        assert len(built) == 1


def test_a_campaign_is_a_path_or_its_text(tmp_path):
    text = '[dispersions."engines.core_1.thrust_scale"]\ndist = "uniform"\nhalf_width = 0.02\n'
    p = tmp_path / "c.toml"
    p.write_text(text)
    by_text = rocketsim.montecarlo(runs=2, fidelity="point-mass", campaign=text)
    by_path = rocketsim.montecarlo(runs=2, fidelity="point-mass", campaign=p)
    by_str = rocketsim.montecarlo(runs=2, fidelity="point-mass", campaign=str(p))
    assert_same(by_text, by_path)
    assert_same(by_text, by_str)
    assert list(by_text)[1] == "engines.core_1.thrust_scale" and list(by_text)[2] == "cutoff_time_s"
    with pytest.raises(FileNotFoundError):
        rocketsim.montecarlo(runs=1, campaign=str(tmp_path / "missing.toml"))
    with pytest.raises(ValueError, match="no_such_key"):
        rocketsim.montecarlo(runs=1, campaign='[dispersions."no_such_key"]\ndist = "normal"\nsigma = 1.0\n')


def test_a_vehicle_file_needs_its_campaign(repo):
    v = rocketsim.Vehicle.load(repo / "data" / "paper" / "vehicle.toml")
    with pytest.raises(ValueError, match="needs its campaign"):
        rocketsim.montecarlo(v, runs=1)
    with pytest.raises(rocketsim.InputError, match="one of"):
        rocketsim.montecarlo(runs=1, fidelity="6dof")
    with pytest.raises(rocketsim.InputError, match="runs"):
        rocketsim.montecarlo(runs=-1)


def test_an_overridden_vehicle_from_a_file_flies_the_same_in_a_process_pool(repo, local):
    v = rocketsim.Vehicle.load(repo / "data" / "paper" / "vehicle.toml").with_overrides(
        {"engines.core_1.thrust_scale": 1.01}
    )
    assert v.overrides == [("engines.core_1.thrust_scale", 1.01)]
    assert v.source_path.endswith("vehicle.toml")
    w = pickle.loads(pickle.dumps(v))
    assert w.overrides == v.overrides and w.source_path == v.source_path
    campaign = repo / "data" / "paper" / "campaign.toml"
    mine = rocketsim.montecarlo(v, campaign=campaign, **{**FAST, "runs": 2})
    # Spawned workers: fresh interpreters that know the vehicle only by what pickles.
    spawn = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=2, mp_context=spawn) as ex:
        theirs = rocketsim.montecarlo(v, campaign=campaign, executor=ex, **{**FAST, "runs": 2})
    assert_same(mine, theirs)
    # The thrust override moved the nominal the draws are made about.
    np.testing.assert_allclose(
        mine["engines.core_1.thrust_scale"] - local["engines.core_1.thrust_scale"][:2], 0.01, atol=1e-12
    )


def test_as_pandas_is_a_dataframe_of_the_same_columns(local):
    pd = pytest.importorskip("pandas")
    df = rocketsim.montecarlo(**FAST, as_pandas=True)
    assert isinstance(df, pd.DataFrame) and list(df.columns) == list(local)
    np.testing.assert_array_equal(df["cutoff_time_s"].to_numpy(), local["cutoff_time_s"])


def test_a_dask_cluster_gives_the_rows_of_the_local_run(local):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as e:
        pytest.skip(f"dask.distributed is not importable ({e}); pip install 'dask[distributed]'")
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, Client(cluster) as client:
        rows = rocketsim.montecarlo(**FAST, executor=client.get_executor())
    for k in range(RUNS):
        for c in local:
            if c == "failure":
                assert rows[c][k] == local[c][k]
            else:
                assert rows[c][k] == local[c][k] or (np.isnan(rows[c][k]) and np.isnan(local[c][k])), (k, c)


def test_the_example_prints_a_summary(repo, capsys, monkeypatch):
    import runpy
    import sys

    monkeypatch.setattr(sys, "argv", ["montecarlo.py", "3", "point-mass"])
    runpy.run_path(str(repo / "python/examples/montecarlo.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert "3 runs at point-mass" in out and "0 stopped or failed" in out
    for label in ("cut-off time (s)", "impact latitude (deg)", "impact longitude (deg)"):
        assert label in out


def test_rows_hold_the_state_at_a_chosen_event_as_a_flight_of_their_values(local):
    # at_event, as `mc --at-event`: each row also holds the state just after stage 1's
    # cut-off, the state a flight of the row's drawn values gives there (the same flight, to
    # the bit); the other columns are the campaign's without it.
    rows = rocketsim.montecarlo(**FAST, at_event="stage1_cutoff")
    for k in local:
        if k == "failure":
            assert list(rows[k]) == list(local[k])
        else:
            np.testing.assert_array_equal(rows[k], local[k], err_msg=k)
    cols = list(rows)
    drawn = cols[1 : cols.index("cutoff_time_s")]
    for k in range(RUNS):
        v = rocketsim.Vehicle.default().with_overrides([(c, float(rows[c][k])) for c in drawn])
        f = rocketsim.simulate(v, fidelity="point-mass")
        t = next(t for t, name, _ in f.events if name == "stage1_cutoff")
        assert rows["at_time_s"][k] == t
        s = f.at(t)
        for c in ("x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "alt_m", "lat_deg", "lon_deg"):
            assert rows["at_" + c][k] == s[c], c
    with pytest.raises(rocketsim.InputError, match="unknown event `stage3_cutoff`"):
        rocketsim.montecarlo(**FAST, at_event="stage3_cutoff")
    with pytest.raises(rocketsim.InputError, match="not both"):
        rocketsim.montecarlo(**FAST, at=30.0, at_event="liftoff")
