"""Agents written in Python: the paper's VMCS in Python flies the C++ trajectory; Python schemes
run in sweeps and recordings; the observation contract."""

import json

import numpy as np
import pytest
import vmcs
from vmcs.agents import GreedyAgent, PaperVmcsAgent


def trajectory(sim):
    out = [sim.positions]
    while not sim.step():
        out.append(sim.positions)
    out.append(sim.positions)
    return np.array(out)


@pytest.mark.parametrize("scenario,extra", [
    (None, {"mission.targets": 4}),
    ("maps/forest.yaml", {"time.timeout_s": 15.0}),  # sensed obstacles feed eq. 4
])
def test_paper_vmcs_in_python_flies_the_cpp_trajectory_for_one_uv(scenario, extra, source):
    s = vmcs.Scenario.load(str(source / scenario)) if scenario else vmcs.Scenario()
    s.uvs.count = 1
    for k, v in extra.items():
        s[k] = v
    cpp = vmcs.Simulator(s)
    py = vmcs.Simulator(s, agent=PaperVmcsAgent)
    a, b = trajectory(cpp), trajectory(py)
    assert a.shape == b.shape and len(a) > 100
    assert np.array_equal(a, b), f"first difference at step {int(np.argmax((a != b).any(axis=(1, 2))))}"
    ca, cb = cpp.summary(), py.summary()
    assert cb["scheme"] == "vmcs-python" and cb["delivered_load"] == ca["delivered_load"]
    if scenario:
        assert ca["rays_cast"] > 0
    st = py.decision_stats
    assert st["decisions"] == len(b) - 1 and st["us_per_decision"] > 0


class Recorder(vmcs.Agent):
    kept = []

    def decide(self, obs):
        Recorder.kept.append(obs)
        return [0.0, 0.0, 1.0]


class Broken(vmcs.Agent):
    def decide(self, obs):
        raise KeyError("broken agent")


class WrongShape(vmcs.Agent):
    def decide(self, obs):
        return [1.0, 2.0]


def test_the_observation_is_valid_during_its_call_only_and_errors_propagate():
    s = vmcs.Scenario()
    s.uvs.count = 2
    sim = vmcs.Simulator(s, agent=Recorder)
    sim.step()
    assert len(Recorder.kept) == 2
    with pytest.raises(RuntimeError, match="observation used after its decide"):
        _ = Recorder.kept[0].position
    assert np.allclose(sim.velocities, [[0, 0, 1], [0, 0, 1]])
    with pytest.raises(KeyError, match="broken agent"):
        vmcs.Simulator(s, agent=Broken).step()
    with pytest.raises(ValueError, match="decide\\(\\) of UV 0: expected 3 numbers"):
        vmcs.Simulator(s, agent=WrongShape).step()


def test_agent_errors_keep_their_type_from_python_and_are_one_line_in_sweeps(tmp_path, source):
    s = vmcs.Scenario()
    s.time.timeout_s = 3.0
    with pytest.raises(KeyError, match="broken agent"):
        vmcs.Simulator(s, agent=Broken).run()
    if "broken-python" not in vmcs.scheme_names():
        vmcs.register_scheme("broken-python", Broken)
    with pytest.raises(KeyError, match="broken agent"):
        vmcs.run_mission(s.with_(scheme="broken-python"))
    exp = tmp_path / "e.yaml"
    exp.write_text(f"""name: broken
seeds: 2
base: {source / 'docs/scenarios/default.yaml'}
scenario:
  time:
    timeout_s: 3
schemes: [vmcs, broken-python]
""")
    r = vmcs.sweep(exp, tmp_path / "rows.jsonl", threads=2)
    assert r["ran"] == 4 and r["failed"] == 2 and r["failed_runs"] == [2, 3]
    assert r["first_error"].endswith("scheme 'broken-python': UV 0: decide() raised KeyError: 'broken agent'")
    assert "\n" not in r["first_error"]
    rows = [json.loads(x) for x in (tmp_path / "rows.jsonl").read_text().splitlines()]
    assert sorted(x.get("failed", False) for x in rows) == [False, False, True, True]
    with pytest.raises(ValueError, match=r"threads: expected an integer in \[1, 4096\], got 0"):
        vmcs.sweep(exp, tmp_path / "more.jsonl", threads=0)


def test_broadcast_gives_the_topology_other_uvs_hear():
    class Chain(vmcs.Agent):
        def decide(self, obs):
            return [0.0, 0.0, 0.0]

        def broadcast(self):  # UV i relays through UV i - 1; UV 0 through the gateway
            return ([self.uv - 1], self.uv + 1)

    s = vmcs.Scenario()
    s.uvs.count = 4
    sim = vmcs.Simulator(s, agent=Chain)
    sim.step(steps=2)
    assert sim.believed_hops.tolist() == [1, 2, 3, 4]
    heard = sim.observation(1)
    for j, c, h in zip(heard["neighbor_ids"], heard["neighbor_hop_counts"], heard["neighbor_next_hops"]):
        assert c == j + 1 and h == [j - 1]

    class Loop(Chain):
        def broadcast(self):
            return ([self.uv], 1)

    with pytest.raises(ValueError, match=r"UV 0: broadcast\(\): next hop: expected -1 \(the gateway\) or another "
                                         r"UV's id in \[0, 3\], got 0"):
        vmcs.Simulator(s, agent=Loop).step()

    class Garbage(Chain):
        def broadcast(self):
            return "gateway"

    with pytest.raises(ValueError, match="expected \\(next_hops, hop_count\\) or None, got 'gateway'"):
        vmcs.Simulator(s, agent=Garbage).step()


def test_each_agent_sees_only_its_own_observation():
    seen = {}

    class Watcher(vmcs.Agent):
        def decide(self, obs):
            seen.setdefault(self.uv, set()).add(obs.uv)
            return np.zeros(3)

    s = vmcs.Scenario()
    s.uvs.count = 4
    vmcs.Simulator(s, agent=Watcher).step(steps=5)
    assert seen == {i: {i} for i in range(4)}


def test_a_scheme_registered_from_python_runs_in_sweeps_and_renders(tmp_path, source, cli):
    if "greedy-python" not in vmcs.scheme_names():
        vmcs.register_scheme("greedy-python", GreedyAgent, "scripted: nearest target, then home")
    with pytest.raises(ValueError, match="registered already"):
        vmcs.register_scheme("greedy-python", GreedyAgent)
    exp = tmp_path / "e.yaml"
    exp.write_text(f"""name: pyscheme
seed: 4
seeds: 2
base: {source / 'docs/scenarios/default.yaml'}
scenario:
  time:
    timeout_s: 6
schemes: [vmcs, greedy-python]
parameters:
  uvs.count: [3, 5]
""")
    r1 = vmcs.sweep(exp, tmp_path / "one.jsonl", threads=1)
    r2 = vmcs.sweep(exp, tmp_path / "two.jsonl", threads=2)
    assert r1 == {"ran": 8, "failed": 0, "failed_runs": [], "first_error": ""} and r2["ran"] == 8

    def rows(p):
        out = {}
        for line in p.read_text().splitlines():
            row = json.loads(line)
            for k in ("wall_time_s", "cpu_time_s", "real_time_factor"):
                row.pop(k, None)
            out[row["run"]] = row
        return out

    a, b = rows(tmp_path / "one.jsonl"), rows(tmp_path / "two.jsonl")
    assert a == b  # the same rows whatever the thread count
    greedy = [r for r in a.values() if r["scheme"] == "greedy-python"]
    assert len(greedy) == 4 and all(r["scheme_counters"]["python_decisions"] > 0 for r in greedy)

    s = vmcs.Scenario()
    s.scheme = "greedy-python"
    s.time.timeout_s = 4.0
    summary = vmcs.run_mission(s, output=tmp_path / "run", record=True)
    assert summary["scheme"] == "greedy-python" and summary["delivered_load"] > 0
    cli("render", tmp_path / "run", "--time", "2", "-o", tmp_path / "still.png")
    assert (tmp_path / "still.png").stat().st_size > 10_000
