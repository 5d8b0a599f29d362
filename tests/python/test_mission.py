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
    assert len(first) == len(again) == 50
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    sim.reset(seed=6)
    sim.step(steps=50)
    assert not np.array_equal(sim.positions, first[-1])
    led = sim.ledger()
    assert abs(led["spawned"] - (led["remaining"] + led["carried"] + led["delivered"] + led["lost"])) < 1e-6
    o = sim.observation(0)
    assert o["position"].shape == (3,) and o["uv"] == 0
    assert set(sim.targets) == {"ids", "positions", "remaining", "initial"}
    with pytest.raises(IndexError, match=r"observation: uv: expected an integer in \[0, 9\], got 10"):
        sim.observation(10)
    with pytest.raises(ValueError, match="actions are for Simulator"):
        sim.step(np.zeros((n, 3)))


@pytest.mark.parametrize("loss", [0.0, 0.3])
def test_links_are_the_pairs_in_radio_range_that_heard_each_other(loss):
    s = vmcs.Scenario()
    s["faults.message_loss"] = loss
    sim = vmcs.Simulator(s)
    sim.step(steps=30)
    sim.begin_step()  # every UV observes now: links and observations are the current state
    pos, r = sim.positions, s.network.range_m
    links = {tuple(x) for x in sim.links}
    heard = {i: set(sim.observation(i)["neighbor_ids"].tolist()) for i in range(sim.num_uvs)}
    expected = {(i, j) for i in heard for j in heard[i] if i < j and i in heard[j]}
    assert links == expected and len(links) > 0
    for i, j in links:
        assert np.linalg.norm(pos[i] - pos[j]) < r
    in_range = {(i, j) for i in range(sim.num_uvs) for j in range(i + 1, sim.num_uvs)
                if np.linalg.norm(pos[i] - pos[j]) < r}
    if loss == 0.0:
        assert links == in_range
    else:  # lost broadcasts: some pairs in range did not hear each other
        assert links < in_range
    gw = np.linalg.norm(pos - sim.gateway, axis=1) < r
    assert np.array_equal(sim.gateway_links, gw)  # open space: no wall blocks a link
    sim.finish_step()


def test_misuse_is_refused_with_a_message_and_a_failed_reset_keeps_the_run():
    s = vmcs.Scenario()
    sim = vmcs.Simulator(s)
    with pytest.raises(RuntimeError, match="no UV has observed yet"):
        sim.observation(0)
    with pytest.raises(ValueError, match=r"steps: expected an integer in \[1, 2147483647\], got 0"):
        sim.step(steps=0)
    sim.step(steps=20)
    before = sim.positions
    with pytest.raises(vmcs.ScenarioError):
        vmcs.Simulator(s.with_(**{"network.range_m": -1}))
    with pytest.raises(TypeError, match="agent: expected a vmcs.Agent subclass"):
        vmcs.Simulator(s, agent=5)

    class Refuses(vmcs.Agent):
        calls = 0

        def __init__(self, uv, mission):
            super().__init__(uv, mission)
            Refuses.calls += 1
            if Refuses.calls > 10:  # the second mission's agents
                raise RuntimeError("no second mission")

        def decide(self, obs):
            return [0.0, 0.0, 0.0]

    agents = vmcs.Simulator(s, agent=Refuses)
    agents.step(steps=3)
    with pytest.raises(RuntimeError, match="no second mission"):
        agents.reset()
    agents.step()  # the first mission goes on
    assert agents.steps == 4
    assert np.array_equal(sim.positions, before)


def test_reset_on_a_map_repeats_a_fresh_simulator(source):
    s = vmcs.Scenario.load(str(source / "maps/forest.yaml"))
    s.time.timeout_s = 5.0
    sim = vmcs.Simulator(s)
    sim.run()
    sim.reset(seed=4)
    a = sim.run()
    b = vmcs.Simulator(s.with_(seed=4)).run()
    same_but_timing(a, b)
    assert sim.scenario.get("world.bounds_m") is not None  # fitted to the map, kept over resets


def test_a_saved_scenario_runs_from_another_folder(source, tmp_path, cli, monkeypatch):
    monkeypatch.chdir(source)
    s = vmcs.Scenario.load("maps/forest.yaml")
    s.time.timeout_s = 3.0
    s.save(tmp_path / "s.yaml")
    assert vmcs.Scenario.load(str(tmp_path / "s.yaml")).world.map == str(source / "maps/forest.bt")
    cli("run", "s.yaml", "-q", "-o", "out", cwd=tmp_path)
    assert (tmp_path / "out/summary.json").exists()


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


def test_the_run_folder_is_the_clis(tmp_path, cli):
    # One writer (swarm::RunFolder) for `vmcs run -o` and run_mission(output=): the same files,
    # byte for byte where nothing is timed, and the same refusal of a bad frame rate.
    s = vmcs.Scenario()
    s.time.timeout_s = 3.0
    s.save(tmp_path / "s.yaml")
    vmcs.run_mission(s, output=tmp_path / "py", record=True, record_rate=20)
    cli("run", "s.yaml", "-q", "-o", "cli", "--record", "--record-rate", "20", cwd=tmp_path)
    py_files = sorted(p.name for p in (tmp_path / "py").iterdir())
    assert py_files == sorted(p.name for p in (tmp_path / "cli").iterdir())
    for name in ("timeseries.csv", "uvs.csv", "recording.bin"):
        assert name in py_files
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    with pytest.raises(vmcs.ScenarioError, match=r"record_rate: expected a rate in \(0, 100\] Hz"):
        vmcs.run_mission(s, output=tmp_path / "bad", record=True, record_rate=1000)
    assert not (tmp_path / "bad").exists()


def test_huge_integers_and_odd_scheme_names_get_messages_not_pybind_errors():
    # Issue 32: steps=2**40, observation(2**64) and seeds past 2**63 gave pybind's "Invoked
    # with ..." instead of a message; register_scheme('../x\0y', ...) was accepted.
    sim = vmcs.Simulator(vmcs.Scenario())
    with pytest.raises(ValueError, match=r"step: steps: expected an integer in \[1, 2147483647\], got 1099511627776"):
        sim.step(steps=2**40)
    sim.step()
    with pytest.raises(IndexError, match=r"observation: uv: expected an integer in \[0, 9\], got 18446744073709551616"):
        sim.observation(2**64)
    with pytest.raises(TypeError, match="observation: uv: expected an integer"):
        sim.observation("0")
    with pytest.raises(ValueError, match=r"reset: seed: expected an integer in \[0, 9223372036854775807\]"):
        sim.reset(2**70)
    with pytest.raises(ValueError, match="uvs.count: expected an integer in"):
        vmcs.Scenario().set("uvs.count", 10**30)
    with pytest.raises(ValueError, match=r"register_scheme: name: expected letters, digits.*got '\.\./x\\x00y'"):
        vmcs.register_scheme("../x\0y", vmcs.Agent)
    with pytest.raises(ValueError, match="sweep: threads"):
        vmcs.sweep("none.yaml", "out.jsonl", threads=2**65)


def test_a_saved_scenario_names_its_files_by_absolute_path(source, tmp_path, monkeypatch):
    # Relative paths in a scenario file are read relative to the file's folder, so save() writes
    # the map and the sensing prior (given relative to the working directory) absolute.
    monkeypatch.chdir(source)
    s = vmcs.Scenario()
    s.set("world.map", "maps/forest.bt")
    s.set("world.sensing_prior", "maps/forest.bt")
    s.save(tmp_path / "s.yaml")
    t = vmcs.Scenario.load(str(tmp_path / "s.yaml"))
    assert t.get("world.map") == str(source / "maps/forest.bt")
    assert t.get("world.sensing_prior") == str(source / "maps/forest.bt")
