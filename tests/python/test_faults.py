"""Avionics faults (simulate(faults=...), Simulation(faults=...)) and the bus log."""

import numpy as np
import pytest

import rocketsim


@pytest.fixture(scope="module")
def nominal():
    return rocketsim.simulate(until=60.0)


def test_a_lost_bus_a_costs_the_flight_its_retries_latency_alone(nominal):
    f = rocketsim.simulate(until=60.0, faults=["bus-a:lost@0"])
    np.testing.assert_array_equal(f.time, nominal.time)
    # Each message fails on A before B carries it: the servo commands arrive 312 µs later
    # in every frame, and that latency is flown. Measured by 60 s: about 1 cm and 4 mm/s;
    # the bound is ten times that, far below what a message lost for good would do.
    np.testing.assert_allclose(f.position, nominal.position, atol=0.1, rtol=0)
    np.testing.assert_allclose(f.velocity, nominal.velocity, atol=0.04, rtol=0)
    assert not np.array_equal(f.position, nominal.position)
    log = f.bus_log
    bus = np.array(log["bus"])
    outcome = np.array(log["outcome"])
    on_a = (bus == "A") & (log["time_s"] >= 0.0)
    assert on_a.sum() > 1000
    assert set(outcome[on_a]) == {"bus-lost"}
    # After a silent BC→RT message the controller asks the RT for its status word on the
    # same bus (mode code 2: subaddress 0), before the retry; on the lost bus, silence too.
    command = np.asarray(log["command_word"])
    inquiry = ((command >> 5) & 0x1F == 0) & (command & 0x1F == 2)
    assert (on_a & inquiry).sum() > 0 and not (inquiry & (bus == "B")).any()
    # Every other transfer is retried on bus B, and gets through there.
    on_b = (bus == "B") & (log["time_s"] >= 0.0)
    assert on_b.sum() == (on_a & ~inquiry).sum()
    assert set(outcome[on_b]) == {"ok"}
    stats = {s["bus"]: s for s in f.bus_stats}
    # Before lift-off (on the pad, t < 0) bus A still worked.
    assert stats["A"]["errors"] == (on_a & ~inquiry).sum()
    assert stats["A"]["transfers"] == (bus == "A").sum()
    assert stats["B"]["retries"] > 0 and stats["B"]["errors"] == 0


def test_a_silent_imu_is_flagged_after_three_cycles_and_navigation_fails_over():
    f = rocketsim.simulate(until=50.0, faults=["imu1:no-response@40"])
    events = {name: t for t, name, _ in f.events}
    assert events["imu1_lost"] == pytest.approx(40.04, abs=1e-9)
    assert events["imu_failover"] == pytest.approx(40.04, abs=1e-9)
    assert f.outcome == "completed"
    log = f.bus_log
    late = (log["time_s"] >= 40.0) & (log["command_word"] == 0x0C26) & (np.array(log["bus"]) == "A")
    assert set(np.array(log["outcome"])[late]) == {"no-response"}
    assert np.all(log["status_word"][late] == -1)
    # The same through a stepped Simulation.
    sim = rocketsim.Simulation(until=50.0, faults="imu1:no-response@40")
    assert sim.finish().events == f.events


def test_the_bus_log_has_the_1553b_words(nominal):
    log = nominal.bus_log
    n = len(log["time_s"])
    assert n > 0
    assert log["time_s"].dtype == np.float64 and log["command_word"].dtype == np.uint16
    assert log["status_word"].dtype == np.int32
    for k in ("bus", "data_words", "outcome"):
        assert isinstance(log[k], list) and len(log[k]) == n, k
    assert log["time_s"].min() >= nominal.time[0] - 1e-9 and log["time_s"].max() <= 60.0 + 1e-3
    # The fields of a 1553B command word: RT address (5 bits), transmit bit, subaddress (5),
    # word count (5). The first transfer is the sequencer's ignition discrete (t = -1 s).
    cw = log["command_word"].astype(int)
    rt, tx, sa, count = cw >> 11, (cw >> 10) & 1, (cw >> 5) & 31, cw & 31
    on_1553 = np.isin(log["bus"], ["A", "B"])
    # The first IMU transfer (subaddress 1, RT to BC): RT 1 transmit, subaddress 1, 6 words
    # = 00001 1 00001 00110 = 0x0C26.
    i = int(np.flatnonzero(on_1553 & (sa == 1) & (tx == 1))[0])
    assert log["command_word"][i] == 0x0C26
    assert (rt[i], tx[i], sa[i], count[i]) == (1, 1, 1, 6)
    assert len(log["data_words"][i]) == 6 and all(isinstance(w, int) for w in log["data_words"][i])
    # Its status word comes from RT 1; the second IMU (RT 2) follows it on the 1553B bus (the
    # 458 frame of the same cycle starts at the same instant on its own wire).
    assert log["status_word"][i] >> 11 == 1 and log["outcome"][i] == "ok"
    j = int(np.flatnonzero(on_1553[i + 1 :])[0]) + i + 1
    assert log["command_word"][j] == 0x1426
    # The transfers are in time order.
    assert np.all(np.diff(log["time_s"]) >= 0.0)
    # Every 1553B transfer has a data word per count, every status word its RT's address.
    for j in np.flatnonzero(on_1553)[:200]:
        assert len(log["data_words"][j]) == count[j] and log["status_word"][j] >> 11 == rt[j]
    # The 458 link has no status word.
    link = ~on_1553
    assert link.any() and np.all(log["status_word"][link] == -1)
    assert set(log["outcome"]) == {"ok"}
    stats = nominal.bus_stats
    assert {s["bus"] for s in stats} >= {"A", "B"}
    for s in stats:
        assert set(s) == {"bus", "transfers", "errors", "retries", "mean_load", "peak_load"}
        assert 0.0 <= s["mean_load"] <= s["peak_load"] <= 1.0
    a = next(s for s in stats if s["bus"] == "A")
    assert a["errors"] == 0 and a["transfers"] == sum(1 for b in log["bus"] if b == "A")


def test_a_stepped_run_shows_the_transfers_so_far():
    sim = rocketsim.Simulation(until=5.0)
    sim.run_until(1.0)
    so_far = sim.flight().bus_log
    # Up to the traffic of the minor frame (20 ms) the computer began at 1.0 s.
    assert len(so_far["time_s"]) > 0 and 1.0 <= so_far["time_s"][-1] < 1.02
    done = sim.finish().bus_log
    n = len(so_far["time_s"])
    np.testing.assert_array_equal(done["command_word"][:n], so_far["command_word"])
    assert len(done["time_s"]) > n


def test_bad_faults_raise_value_errors_that_say_what_is_valid():
    with pytest.raises(ValueError, match="no-response, parity, message-error, lost, corrupt"):
        rocketsim.simulate(until=1.0, faults=["imu1:explode@40"])
    with pytest.raises(ValueError, match="TERMINAL:KIND@TIME_S"):
        rocketsim.Simulation(until=1.0, faults=["imu1-no-response"])
    with pytest.raises(ValueError, match="unknown fault target `imu9`.*imu1"):
        rocketsim.simulate(until=1.0, faults=["imu9:no-response@1"])
    with pytest.raises(ValueError, match="`lost` is for bus-a/bus-b"):
        rocketsim.Simulation(until=1.0, faults=["imu1:lost@1"])
    with pytest.raises(TypeError, match="faults"):
        rocketsim.simulate(until=1.0, faults=[40])
    # InputError is the ValueError the module raises for every refused argument.
    with pytest.raises(rocketsim.InputError):
        rocketsim.simulate(until=1.0, faults=["x"])


def test_the_state_between_samples_of_a_run_with_a_computer_has_nan_gnc_columns():
    # Point mass: no flight computer, so the GNC columns are not applicable (NaN) at every
    # sample; the cut-off functional is evaluated on the true state.
    sim = rocketsim.Simulation(fidelity="point-mass", until=2.0)
    sim.run_until(1.0)
    sim.step(3)
    assert np.isnan(sim.state["pitch_error_deg"]) and np.isnan(sim.state["nav_dx_m"])
    assert np.isnan(sim.flight().at(1.0)["pitch_error_deg"])
    assert np.isfinite(sim.flight().at(1.0)["cutoff_to_go_m"])
