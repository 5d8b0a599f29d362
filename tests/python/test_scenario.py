"""Scenarios from Python: every key readable and settable, and the CLI's errors as exceptions."""

import math
import re

import pytest
import vmcs

BAD = [
    "uvs:\n  count: 0\n",
    "uvs:\n  colour: red\n",
    "network:\n  range_m: .nan\n",
    "network:\n  range_m: thirty\n",
    "mission:\n  targets: -3\n",
    "vmcs:\n  gateway_reconnect_probability: 2\n",
    "scheme: telepathy\n",
    "uvs: [\n",
]


def without_python_schemes(message: str) -> str:
    """The message as the CLI, which knows no scheme registered from Python, says it."""
    for name in vmcs.python_schemes():
        message = re.sub(", " + re.escape(name) + r"\b", "", message)
    return message


@pytest.mark.parametrize("yaml", BAD)
def test_a_bad_scenario_raises_the_message_the_cli_prints(yaml, tmp_path, cli):
    f = tmp_path / "bad.yaml"
    f.write_text(yaml)
    p = cli("run", f, "-o", tmp_path / "out", check=False)
    assert p.returncode == 2
    line = p.stderr.strip()
    assert line.count("\n") == 0 and line.startswith("vmcs run: error: ")
    with pytest.raises(vmcs.ScenarioError) as e:
        vmcs.Scenario.load(str(f))
    assert without_python_schemes(str(e.value)) == line[len("vmcs run: error: "):]
    assert isinstance(e.value, vmcs.InputError) and isinstance(e.value, ValueError)
    assert not (tmp_path / "out").exists()


def test_every_key_reads_and_a_file_round_trips(source):
    s = vmcs.Scenario.load(str(source / "docs/scenarios/default.yaml"))
    keys = s.keys()
    assert len(keys) > 50 and "uvs.count" in keys and "seed" in keys
    settings = {x["key"]: x for x in s.settings()}
    assert settings["network.range_m"]["unit"] == "m" and settings["network.range_m"]["type"] == "number"
    for k in keys:  # every value reads back as plain Python, and writes back unchanged
        v = s.get(k)
        s.set(k, v)
        assert s.get(k) == v or (isinstance(v, float) and math.isnan(v))
    again = vmcs.Scenario.from_yaml(s.to_yaml())
    assert again.to_dict() == s.to_dict()


def test_keys_as_items_and_attributes_and_bad_values_keep_the_old_one():
    s = vmcs.Scenario()
    assert s.uvs.count == s["uvs.count"] == 10
    s.uvs.count = 20
    s["network.range_m"] = 40
    s.seed = 7
    assert (s.get("uvs.count"), s.network.range_m, s.seed) == (20, 40.0, 7)
    with pytest.raises(vmcs.ScenarioError, match=r"uvs.count: expected an integer in \[1, 100000\], got -3"):
        s.uvs.count = -3
    assert s.uvs.count == 20
    with pytest.raises(vmcs.ScenarioError, match="uvs.nope: unknown key"):
        s["uvs.nope"] = 1
    with pytest.raises(AttributeError):
        _ = s.uvs.nope
    s.mission.gateway_m = [10, 10, 5]
    assert s.mission.gateway_m == [10.0, 10.0, 5.0]
    s.world.bounds_m = None
    assert s.world.bounds_m is None
    c = s.with_(**{"uvs.count": 3})
    assert c.uvs.count == 3 and s.uvs.count == 20


def test_validate_checks_the_rules_between_fields_like_the_cli(tmp_path, cli):
    s = vmcs.Scenario()
    s.scheme = "nonexistent"  # a single key may hold any word; the run's check refuses it
    with pytest.raises(vmcs.ScenarioError, match="scheme: expected one of vmcs"):
        s.validate()
    with pytest.raises(vmcs.ScenarioError, match="scheme: expected one of vmcs"):
        vmcs.run_mission(s)
    f = tmp_path / "s.yaml"
    s.save(f)
    p = cli("run", f, "-o", tmp_path / "o", check=False)
    assert p.returncode == 2
    with pytest.raises(vmcs.ScenarioError) as e:
        vmcs.Scenario.load(str(f))
    assert p.stderr.strip() == "vmcs run: error: " + without_python_schemes(str(e.value))
