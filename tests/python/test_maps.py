"""Maps and planning from Python against the CLI, and the potentials against their equations."""

import json
import math

import numpy as np
import pytest
import vmcs


def test_map_info_is_the_clis(source, cli):
    expected = json.loads(cli("map", "info", source / "maps/forest.bt", "--json").stdout)
    m = vmcs.load_map(str(source / "maps/forest.bt"))
    assert m.info == expected == vmcs.map_info(str(source / "maps/forest.bt"))
    lo, hi = m.bounds
    assert m.resolution == expected["resolution_m"] and lo.shape == (3,) and (hi > lo).all()
    with pytest.raises(vmcs.MapError, match="nope.bt"):
        vmcs.load_map(str(source / "maps/nope.bt"))


def test_a_point_query_is_the_clis(source, cli):
    forest = vmcs.load_map(str(source / "maps/forest.bt"))
    for point, radius in (((50, 50, 25), 0.5), ((-3, 50, 25), 0.5), ((50, 50, 49.8), 0.5), ((5, 5, 2), 2.0)):
        expected = json.loads(cli("map", "query", source / "maps/forest.bt", ",".join(map(str, point)),
                                  "--radius", str(radius), "--json").stdout)
        expected.pop("map")
        assert forest.query(point, radius=radius) == expected
    q = forest.query((-3, 50, 25))
    assert not q["fits"] and q["problem"] == "outside_box" and q["reason"] == "3 m outside the map's box on x"
    with pytest.raises(ValueError, match="query: radius: expected a number in"):
        forest.query((1, 2, 3), radius=-1)
    # A refused plan start says why, in the same words.
    with pytest.raises(ValueError, match="got \\[-50, 5, 2\\]: 50 m outside the map's box on x"):
        vmcs.plan(forest, (-50, 5, 2), (90, 90, 5))


def test_a_generated_map_is_the_one_the_cli_writes(tmp_path, cli):
    cli("map", "generate", "boxes", "--seed", "3", "--density", "0.05", "-o", tmp_path / "cli.bt")
    m = vmcs.generate_map("boxes", seed=3, density=0.05, output=str(tmp_path / "py.bt"))
    assert (tmp_path / "py.bt").read_bytes() == (tmp_path / "cli.bt").read_bytes()
    assert m.info["occupied_volume_m3"] == vmcs.map_info(str(tmp_path / "cli.bt"))["occupied_volume_m3"]
    with pytest.raises(ValueError, match="expected forest, urban or boxes, got 'caves'"):
        vmcs.generate_map("caves")
    with pytest.raises(ValueError, match="size: expected 3 numbers"):
        vmcs.generate_map("boxes", size=(10, 10))


def test_planning_with_two_ompl_planners(source, cli, tmp_path):
    forest = vmcs.load_map(str(source / "maps/forest.bt"))
    start, goal = (5, 5, 2), (90, 90, 5)
    for planner in ("RRTConnect", "BITstar"):
        r = vmcs.plan(forest, start, goal, planner=planner, time=0.5, seed=2)
        w = r["waypoints_m"]
        assert r["solved"] and w.shape[1] == 3 and len(w) >= 2
        assert np.allclose(w[0], start) and np.allclose(w[-1], goal)
        assert all(forest.is_free(p, 0.5) for p in w)
        assert r["path_length_m"] == pytest.approx(np.linalg.norm(np.diff(w, axis=0), axis=1).sum())
    # RRTConnect stops at its first solution: the same seed gives the CLI's path.
    cli("plan", "--map", source / "maps/forest.bt", "--from", "5,5,2", "--to", "90,90,5", "--seed", "2",
        "--json", tmp_path / "p.json")
    assert np.array_equal(vmcs.plan(str(source / "maps/forest.bt"), start, goal, seed=2)["waypoints_m"],
                          np.array(json.loads((tmp_path / "p.json").read_text())["waypoints_m"]))
    with pytest.raises(ValueError, match="start"):
        vmcs.plan(forest, (-50, 5, 2), goal)
    with pytest.raises(ValueError, match="planner: expected one of"):
        vmcs.plan(forest, start, goal, planner="Teleport")
    # An end just outside the box: the message offers the nearest valid point; snap_m plans from it.
    with pytest.raises(ValueError, match="the nearest valid point is .* snap_m .* plans from it"):
        vmcs.plan(forest, (-0.3, 5, 2), goal)
    s = vmcs.plan(forest, (-0.3, 5, 2), goal, snap_m=2.0, seed=2)
    assert s["solved"] and s["snapped_to_m"] is None
    assert np.allclose(s["waypoints_m"][0], s["snapped_from_m"]) and forest.is_free(s["snapped_from_m"], 0.5)
    with pytest.raises(ValueError, match="no valid point within 0.1 m \\(snap_m\\)"):
        vmcs.plan(forest, (-0.3, 5, 2), goal, snap_m=0.1)
    assert "BITstar" in vmcs.planner_names()


def test_the_potentials_are_their_equations():
    p = vmcs.potentials.Options()
    me, other = np.array([0.0, 0.0, 0.0]), np.array([3.0, 4.0, 0.0])
    d = 5.0
    # eq. 3: -log(d / D_c) (P_i - P_o) / d
    assert np.allclose(vmcs.potentials.collision_term(me, other, p), -math.log(d / p.collision_range) * (me - other) / d)
    # eq. 5: (D_m - d) (P_m - P_i) / d
    assert np.allclose(vmcs.potentials.mission_term(me, other, p), (p.mission_range - d) * (other - me) / d)
    # eq. 8: exp(d - D_n) unit(P_h - P_i)
    assert np.allclose(vmcs.potentials.network(me, [other], p), math.exp(d - p.comm_range) * (other - me) / d)
    # eq. 1: capped at V_max
    v = vmcs.potentials.move_velocity([100.0, 0, 0], max_speed=20.0)
    assert np.allclose(v, [20.0, 0, 0])
    # eq. 2
    fc, fm, fn = np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, 1.0])
    assert np.allclose(vmcs.potentials.total(fc, fm, fn, p), [p.gain_collision, p.gain_mission, p.gain_network])
    o = vmcs.potentials.vmcs_options(vmcs.Scenario())
    assert o.potentials.comm_range == vmcs.Scenario().network.range_m
