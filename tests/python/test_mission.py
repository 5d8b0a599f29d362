"""Missions from Python: the same summary as the CLI, stepping, arrays, outputs and recordings."""

import json

import numpy as np
import pytest
import vmcs

TIMING = {"wall_time_s", "cpu_time_s", "real_time_factor"}


def same_but_timing(a: dict, b: dict):
    assert set(a) == set(b)
    for k in a:
        if k not in TIMING:
            assert a[k] == b[k], k


@pytest.mark.parametrize("scenario,seed,extra", [("docs/scenarios/default.yaml", 3, {}),
                                                  ("maps/forest.yaml", 2, {"time.timeout_s": 8.0})])
def test_a_mission_from_python_equals_the_cli_summary(scenario, seed, extra, source, tmp_path, cli):
    s = vmcs.Scenario.load(str(source / scenario))
    s.seed = seed
    for k, v in extra.items():
        s[k] = v
    f = tmp_path / "s.yaml"
    s.save(f)
    cli("run", f, "-o", tmp_path / "cli", "-q")
    expected = json.loads((tmp_path / "cli/summary.json").read_text())
    got = vmcs.run_mission(s)
    same_but_timing(got, expected)
    assert got["seed"] == seed and got["scheme"] == "vmcs"


def test_the_done_when_line(source, monkeypatch):
    monkeypatch.chdir(source)
    assert vmcs.run_mission(vmcs.Scenario.load("docs/scenarios/default.yaml"))["completed"] is True


def test_stepping_gives_the_run_and_reset_repeats_it():
    s = vmcs.Scenario()
    s.seed = 5
    sim = vmcs.Simulator(s)
    n = sim.num_uvs
    first = []
    while not sim.step():
        if sim.steps <= 50:
            first.append(sim.positions)
        assert sim.positions.shape == (n, 3) and sim.loads.shape == (n,)
        assert sim.hop_counts.dtype == np.int32 and sim.links.shape[1] == 2
    same_but_timing(sim.summary(), vmcs.run_mission(s))
    sim.reset()
    again = [sim.positions for _ in range(50) if not sim.step()]
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    sim.reset(seed=6)
    sim.step(steps=50)
    assert not np.array_equal(sim.positions, first[-1])
    led = sim.ledger()
    assert abs(led["spawned"] - (led["remaining"] + led["carried"] + led["delivered"] + led["lost"])) < 1e-6
    o = sim.observation(0)
    assert o["position"].shape == (3,) and o["uv"] == 0
    assert set(sim.targets) == {"ids", "positions", "remaining", "initial"}
    with pytest.raises(IndexError, match="observation: uv: expected 0 to 9, got 10"):
        sim.observation(10)
    with pytest.raises(ValueError, match="actions are for Simulator"):
        sim.step(np.zeros((n, 3)))


def test_links_are_the_pairs_in_radio_range():
    s = vmcs.Scenario()
    sim = vmcs.Simulator(s)
    sim.step(steps=30)
    # The link list is what the UVs heard at the start of the last step, before they moved.
    sim.step()
    links = {tuple(x) for x in sim.links}
    for i in range(sim.num_uvs):
        heard = set(sim.observation(i)["neighbor_ids"].tolist())
        assert heard == {j for a, j in links if a == i} | {a for a, j in links if j == i}


def test_outputs_and_a_recording_the_reader_reads(tmp_path):
    s = vmcs.Scenario()
    s.time.timeout_s = 3.0
    out = tmp_path / "run"
    summary = vmcs.run_mission(s, output=out, record=True, record_rate=20)
    assert json.loads((out / "summary.json").read_text())["steps"] == summary["steps"]
    rec = vmcs.recording.load(str(out))
    assert rec.uv_pos.shape[1:] == (10, 3) and len(rec.times) >= 3 * 20
    with pytest.raises(vmcs.OutputError):
        (tmp_path / "mine").mkdir()
        (tmp_path / "mine/notes.txt").write_text("not a run")
        vmcs.run_mission(s, output=tmp_path / "mine")
    assert (tmp_path / "mine/notes.txt").read_text() == "not a run"
    with pytest.raises(ValueError, match="record=True needs output="):
        vmcs.run_mission(s, record=True)
