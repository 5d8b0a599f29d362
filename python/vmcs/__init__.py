"""vmcs: decentralized APF swarm control of unmanned vehicles in 3D occupancy maps, from Python.

The C++ library (scenarios, missions, the simulator, OctoMap worlds, OMPL planners, the
paper's potentials) through pybind11, plus pure-Python parts: agents written in Python
(:class:`Agent`), a PettingZoo-shaped multi-agent environment (:mod:`vmcs.env`), the
reader of ``--record`` folders (:mod:`vmcs.recording`) and the analysis of results: sweep
rows (:mod:`vmcs.results`), statistics (:mod:`vmcs.stats`), the verdicts on the paper's
claims (:mod:`vmcs.claims`, :mod:`vmcs.faults`), the report (:mod:`vmcs.report`) and the
calibration study (:mod:`vmcs.calibration`). docs/python.md is the guide.

The compiled extension (``vmcs._vmcs``) is loaded when a name that needs it is first used
(``vmcs.Scenario``, ``vmcs.sweep(...)``, ...), not by ``import vmcs``: the analysis modules
and the recording reader import without it, e.g. in a notebook that only has results.

Arrays are numpy float64 (int32 for ids and hop counts) copies, taken when read; positions
are world-frame metres, times seconds, loads load units.
"""

from __future__ import annotations

import importlib as _importlib
import os as _os
from typing import TYPE_CHECKING as _TYPE_CHECKING

if _TYPE_CHECKING:  # names of the annotations below (the extension itself is loaded on first use)
    from ._vmcs import MissionInfo, Observation, Scenario

#: The public names the compiled extension defines (loaded on first use, _extension()).
_EXTENSION_NAMES = (
    "InputError", "Map", "MapError", "MissionInfo", "Observation", "OutputError", "RecordingError", "Scenario",
    "ScenarioError", "Simulator", "generate_map", "load_map", "map_info", "plan", "planner_names", "potentials",
)
#: The pure-Python submodules, imported on first use as attributes (vmcs.stats, ...).
_SUBMODULES = ("agents", "bench", "calibration", "claims", "env", "faults", "recording", "report", "results",
               "stats")
_ext = None  # the extension module once loaded


def _extension():
    """The compiled extension, imported on first use: its public names become this module's
    and :class:`Scenario` gets its Python conveniences (_dress_scenario)."""
    global _ext
    if _ext is None:
        try:
            ext = _importlib.import_module("._vmcs", __name__)
        except ImportError as e:
            raise ImportError(f"vmcs: the compiled extension vmcs._vmcs is not importable ({e}); build the package "
                              "(scripts/setup.sh) and put build/python on PYTHONPATH, or install it (docs/python.md). "
                              "The analysis modules (vmcs.results, vmcs.stats, vmcs.claims, vmcs.faults, "
                              "vmcs.report) and vmcs.recording work without it", name=e.name, path=e.path) from e
        _dress_scenario(ext.Scenario)
        g = globals()
        for n in _EXTENSION_NAMES:
            g[n] = getattr(ext, n)
        _ext = ext
    return _ext

__all__ = [
    "Agent", "InputError", "Map", "MapError", "MissionInfo", "Observation", "OutputError", "RecordingError",
    "Scenario", "ScenarioError", "Simulator", "generate_map", "load_map", "map_info", "plan", "planner_names",
    "potentials", "python_schemes", "register_scheme", "run_mission", "scheme_names", "sweep",
]


class Agent:
    """One UV's decision maker, for ``vmcs.Simulator(scenario, agent=MyAgent)`` and
    ``vmcs.register_scheme(name, MyAgent)``.

    One instance is made per UV at every reset, as ``MyAgent(uv, mission)`` (``mission`` a
    :class:`MissionInfo`: ``num_uvs``, ``seed``, ``dt``, ``scenario``). Each control step the
    simulator calls ``decide(obs)`` with that UV's own :class:`Observation` only (the
    decentralization of VMCS); it returns the displacement D of eq. 1, three numbers in m/s:
    the UV moves to P_i + tau * D (the simulator caps |D| at uvs.max_speed_mps and keeps the UV
    in the world box). The observation is valid during the call only: copy what you keep.

    Optional: ``broadcast()`` returning ``(next_hops, hop_count)`` (the topology state other
    UVs hear, Algorithm 1's H and c; next hop -1 is the gateway), or None for the default
    (the gateway, one hop). Random draws: seed them from ``(mission.seed, uv)``, e.g.
    ``numpy.random.default_rng((mission.seed, uv))``, so a run repeats exactly.
    """

    name = None  #: scheme name in summaries (default: the class name)

    def __init__(self, uv: int, mission: MissionInfo):
        self.uv = uv
        self.mission = mission

    def decide(self, obs: Observation):  # pragma: no cover - the interface
        raise NotImplementedError("an Agent implements decide(observation) -> displacement (m/s)")


def _load(scenario) -> Scenario:
    ext = _extension()
    if isinstance(scenario, ext.Scenario):
        return scenario
    if isinstance(scenario, (str, _os.PathLike)):
        return ext.Scenario.load(_os.fspath(scenario))
    raise TypeError(f"scenario: expected a vmcs.Scenario or a path to a scenario YAML file, got {scenario!r}")


def run_mission(scenario, output=None, record=False, record_rate=10.0) -> dict:
    """Runs one mission to its end; returns summary.json as a dict (docs/outputs.md).

    ``scenario``: a :class:`Scenario` or a file path. ``output``: also write the run folder
    ``vmcs run -o`` writes (all or nothing; a previous run there is replaced, anything else
    refused). ``record=True``: with a recording at ``record_rate`` frames per simulated
    second for ``vmcs render`` / ``vmcs replay``. Raises ScenarioError with the CLI's message.
    """
    return _extension().run_mission(_load(scenario), None if output is None else _os.fspath(output), record,
                                    record_rate)


def sweep(experiment, output, threads=1, resume=False) -> dict:
    """Runs an experiment file as ``vmcs sweep`` does, one JSON line per run into ``output``;
    schemes registered from this process (:func:`register_scheme`) run too. Returns
    ``{ran, failed, failed_runs, first_error}``."""
    return _extension().sweep(_os.fspath(experiment), _os.fspath(output), threads, resume)


_python_schemes: list = []


def register_scheme(name: str, agent, description: str = "") -> None:
    """Registers a scheme whose agents are made by ``agent(uv, mission_info)`` (an
    :class:`Agent` subclass), under ``name``: from then on runs, sweeps and recordings started
    from this process (:func:`run_mission`, :func:`sweep`, :class:`Simulator`) accept
    ``scheme: name`` like any scheme, and its recordings render with ``vmcs render``.
    The CLI, a separate process, does not know it. A name can be registered once."""
    _extension().register_scheme(name, agent, description)
    _python_schemes.append(name)


def python_schemes() -> list:
    """The schemes registered from Python in this process."""
    return list(_python_schemes)


def scheme_names() -> list:
    """The registered scheme names (C++ ones and those registered from Python)."""
    return [n.strip() for n in _extension().scheme_names().split(",") if n.strip()]


# ---- Scenario: dotted keys as items and as attributes ------------------------------------

class _Section:
    """``scenario.uvs``: the keys under one prefix, read and set as attributes."""

    __slots__ = ("_scenario", "_prefix")

    def __init__(self, scenario, prefix):
        object.__setattr__(self, "_scenario", scenario)
        object.__setattr__(self, "_prefix", prefix)

    def __getattr__(self, name):
        return _attribute(self._scenario, f"{self._prefix}.{name}")

    def __setattr__(self, name, value):
        self._scenario.set(f"{self._prefix}.{name}", value)

    def __dir__(self):
        p = self._prefix + "."
        return sorted({k[len(p):].split(".")[0] for k in self._scenario.keys() if k.startswith(p)})

    def __repr__(self):
        return f"<scenario section {self._prefix}: {', '.join(self.__dir__())}>"


def _attribute(scenario, key):
    keys = scenario.keys()
    if key in keys:
        return scenario.get(key)
    if any(k.startswith(key + ".") for k in keys):
        return _Section(scenario, key)
    raise AttributeError(f"{key}: unknown key (docs/scenario-reference.md lists the keys)")


def _scenario_getattr(self, name):
    if name.startswith("__"):
        raise AttributeError(name)
    return _attribute(self, name)


_own_attributes = {"origin"}


def _scenario_setattr(self, name, value):
    if name in _own_attributes or name.startswith("_"):
        object.__setattr__(self, name, value)
    else:
        self.set(name, value)


def _scenario_to_dict(self) -> dict:
    """Every key as a nested dict (what a scenario file holds)."""
    out: dict = {}
    for k in self.keys():
        node = out
        parts = k.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = self.get(k)
    return out


def _scenario_save(self, path) -> None:
    """Writes the scenario as YAML (``to_yaml()``), all or nothing; ``vmcs run FILE`` runs it
    from any folder: a relative ``world.map`` (relative to the working directory, as this
    object holds it) is written as an absolute path, and so is ``world.sensing_prior``."""
    out = self
    for key in ("world.map", "world.sensing_prior"):
        m = out.get(key)
        if m and not _os.path.isabs(m):
            out = out.copy() if out is self else out
            out.set(key, _os.path.abspath(m))
    tmp = f"{_os.fspath(path)}.tmp-{_os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(out.to_yaml())
    _os.replace(tmp, path)


def _scenario_with(self, **changes) -> Scenario:
    """A copy with dotted keys changed: ``s.with_(**{"uvs.count": 20})`` or ``s.with_(seed=3)``."""
    c = self.copy()
    for k, v in changes.items():
        c.set(k, v)
    return c


def _dress_scenario(cls) -> None:
    """Dotted keys as items and attributes, to_dict, save and with_ on the extension's Scenario."""
    cls.__getattr__ = _scenario_getattr
    cls.__setattr__ = _scenario_setattr
    cls.__getitem__ = lambda self, key: self.get(key)
    cls.__setitem__ = lambda self, key, value: self.set(key, value)
    cls.__contains__ = lambda self, key: key in self.keys()
    cls.__repr__ = lambda self: (f"<vmcs.Scenario from {self.origin}: scheme {self.get('scheme')}, "
                                 f"{self.get('uvs.count')} UVs, seed {self.get('seed')}>")
    cls.to_dict = _scenario_to_dict
    cls.save = _scenario_save
    cls.with_ = _scenario_with


def __getattr__(name):
    # The extension's names load it on first use (PEP 562); the submodules (numpy, scipy,
    # matplotlib behind some of them) are imported when first used, so `import vmcs` needs
    # neither the extension nor numpy.
    if name in _EXTENSION_NAMES:
        _extension()
        return globals()[name]
    if name == "_vmcs":
        return _extension()
    if name in _SUBMODULES:
        return _importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'vmcs' has no attribute '{name}'")


def __dir__():
    return sorted(set(globals()) | set(_EXTENSION_NAMES) | set(_SUBMODULES))
