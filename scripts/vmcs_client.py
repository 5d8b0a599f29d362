#!/usr/bin/env python3
"""A small client of the vmcs planning service (`vmcs serve`, docs/service.md).

Usage:
  vmcs_client.py [--url URL] [--token-file F] health
  vmcs_client.py [...] load MAP                      # a map name in the server's --map-dir
  vmcs_client.py [...] plan MAP --from X,Y,Z --to X,Y,Z [--planner RRTConnect] [--time 1] [--radius 0.5] [--seed 1]
  vmcs_client.py [...] mission SCENARIO.yaml [--no-wait] [--timeseries OUT.csv]

Prints JSON answers on stdout. Exit status: 0 done (plan solved, mission done), 1 not
(unsolved, mission failed/cancelled/interrupted), 2 the server refused the request (its
error message on stderr), 3 the server could not be reached.
Needs Python's requests (Debian: python3-requests).
"""
import argparse
import json
import sys
import time

import requests


class ServiceError(Exception):
    """A 4xx/5xx answer: status, the field it names, its message."""

    def __init__(self, status, field, message):
        super().__init__(f"{status}: {message}")
        self.status, self.field, self.message = status, field, message


class Client:
    """Calls the /v1 routes of a vmcs server; one keep-alive session."""

    def __init__(self, url="http://127.0.0.1:8080", token=None, timeout=60.0):
        self.url = url.rstrip("/")
        self.timeout = timeout
        self.session = requests.Session()
        if token:
            self.session.headers["Authorization"] = f"Bearer {token}"

    def _call(self, method, path, **kw):
        r = self.session.request(method, self.url + path, timeout=self.timeout, **kw)
        if r.status_code >= 400:
            try:
                e = r.json()["error"]
                raise ServiceError(r.status_code, e.get("field", ""), e.get("message", r.text))
            except (ValueError, KeyError):
                raise ServiceError(r.status_code, "", r.text) from None
        return r

    def health(self):
        return self._call("GET", "/v1/health").json()

    def load_map(self, name, unknown="occupied"):
        return self._call("POST", "/v1/maps", json={"name": name, "unknown": unknown}).json()

    def plan(self, map_name, start, goal, planner="RRTConnect", time_s=1.0, radius_m=0.5, seed=1, **extra):
        body = {"map": map_name, "from": list(start), "to": list(goal), "planner": planner,
                "time_s": time_s, "radius_m": radius_m, "seed": seed, **extra}
        return self._call("POST", "/v1/plan", json=body).json()

    def submit_mission(self, scenario_yaml):
        return self._call("POST", "/v1/missions", data=scenario_yaml.encode(),
                          headers={"Content-Type": "application/yaml"}).json()["id"]

    def mission(self, mission_id):
        return self._call("GET", f"/v1/missions/{mission_id}").json()

    def wait_mission(self, mission_id, poll_s=0.2, progress=None):
        while True:
            m = self.mission(mission_id)
            if m["state"] not in ("queued", "running", "cancelling"):
                return m
            if progress and "progress" in m:
                progress(m)
            time.sleep(poll_s)

    def timeseries(self, mission_id):
        return self._call("GET", f"/v1/missions/{mission_id}/timeseries").text

    def cancel(self, mission_id):
        return self._call("DELETE", f"/v1/missions/{mission_id}").json()


def point(text):
    try:
        p = [float(v) for v in text.split(",")]
    except ValueError:
        p = []
    if len(p) != 3:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in m, got '{text}'")
    return p


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", default="http://127.0.0.1:8080", help="the server (default: %(default)s)")
    ap.add_argument("--token-file", help="file holding the server's bearer token")
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("health", help="the server's health")
    p = sub.add_parser("load", help="load a map of the server's --map-dir")
    p.add_argument("map")
    p = sub.add_parser("plan", help="one OMPL query")
    p.add_argument("map")
    p.add_argument("--from", dest="start", type=point, required=True, help="X,Y,Z in m (map frame)")
    p.add_argument("--to", dest="goal", type=point, required=True, help="X,Y,Z in m (map frame)")
    p.add_argument("--planner", default="RRTConnect")
    p.add_argument("--time", type=float, default=1.0, help="planning budget, s")
    p.add_argument("--radius", type=float, default=0.5, help="body radius, m")
    p.add_argument("--seed", type=int, default=1)
    p = sub.add_parser("mission", help="run a scenario and wait for its summary")
    p.add_argument("scenario", help="scenario YAML (world.map: a map name of the server's --map-dir)")
    p.add_argument("--no-wait", action="store_true", help="print the id and return")
    p.add_argument("--timeseries", help="write the mission's timeseries.csv here when done")
    a = ap.parse_args(argv)
    token = None
    if a.token_file:
        with open(a.token_file, encoding="utf-8") as f:
            token = f.read().strip()
    c = Client(a.url, token)
    try:
        if a.cmd == "health":
            print(json.dumps(c.health(), indent=2))
            return 0
        if a.cmd == "load":
            print(json.dumps(c.load_map(a.map), indent=2))
            return 0
        if a.cmd == "plan":
            r = c.plan(a.map, a.start, a.goal, a.planner, a.time, a.radius, a.seed)
            print(json.dumps(r, indent=2))
            return 0 if r["solved"] else 1
        with open(a.scenario, encoding="utf-8") as f:
            mid = c.submit_mission(f.read())
        if a.no_wait:
            print(json.dumps({"id": mid}))
            return 0

        def show(m):
            pr = m["progress"]
            print(f"\r{mid}: {m['state']} t = {pr['sim_time_s']:.1f} / {pr['timeout_s']:.1f} s", end="",
                  file=sys.stderr, flush=True)

        m = c.wait_mission(mid, progress=show if sys.stderr.isatty() else None)
        if sys.stderr.isatty():
            print(file=sys.stderr)
        print(json.dumps(m, indent=2))
        if m["state"] == "done" and a.timeseries:
            with open(a.timeseries, "w", encoding="utf-8") as f:
                f.write(c.timeseries(mid))
        return 0 if m["state"] == "done" else 1
    except ServiceError as e:
        print(f"vmcs_client: {e.status} {e.field}: {e.message}", file=sys.stderr)
        return 2
    except requests.ConnectionError as e:
        print(f"vmcs_client: cannot reach {a.url}: {e}", file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main())
