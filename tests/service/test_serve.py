#!/usr/bin/env python3
"""`vmcs serve` as a process: bad flags, the Python client planning and running a mission,
SIGTERM while a mission runs (exit 0, the mission recorded as interrupted), and a restart that
still has the finished mission. Usage: PYTHONPATH=scripts test_serve.py VMCS_BINARY SOURCE_DIR
(scripts/vmcs_client.py; CTest sets PYTHONPATH, tests/service/CMakeLists.txt)."""
import atexit
import os
import signal
import subprocess
import sys
import tempfile
import time

import yaml

vmcs, src = sys.argv[1], sys.argv[2]
import vmcs_client  # noqa: E402  (scripts/, on PYTHONPATH)

failures = []
started = []  # every server this test starts: killed at exit, whatever failed (an orphan would hold ctest's pipe)


@atexit.register
def _kill_servers():
    for p in started:
        if p.poll() is None:
            p.kill()


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def start(data, port_file, *extra):
    if os.path.exists(port_file):
        os.remove(port_file)
    p = subprocess.Popen([vmcs, "serve", "--map-dir", os.path.join(src, "maps"), "--data-dir", data, "--port", "0",
                          "--port-file", port_file, *extra], stderr=subprocess.PIPE, text=True)
    started.append(p)
    for _ in range(300):
        if os.path.exists(port_file):
            with open(port_file, encoding="utf-8") as f:
                return p, int(f.read())
        if p.poll() is not None:
            break
        time.sleep(0.05)
    raise SystemExit("vmcs serve did not start: " + (p.stderr.read() if p.poll() is not None else "timeout"))


with tempfile.TemporaryDirectory(prefix="vmcs-serve-") as tmp:
    data = os.path.join(tmp, "data")
    port_file = os.path.join(tmp, "port")
    token_file = os.path.join(tmp, "token")
    with open(token_file, "w", encoding="utf-8") as f:
        f.write("t0ken\n")

    # Bad flags: one line naming the flag, exit 2, nothing started.
    r = subprocess.run([vmcs, "serve", "--map-dir", os.path.join(tmp, "nope"), "--data-dir", data],
                       capture_output=True, text=True, timeout=30)
    check(r.returncode == 2 and "--map-dir" in r.stderr and r.stderr.count("\n") == 1,
          f"a missing --map-dir: exit 2 naming it ({r.returncode}: {r.stderr.strip()})")
    r = subprocess.run([vmcs, "serve", "--map-dir", os.path.join(src, "maps"), "--data-dir", data,
                        "--host", "0.0.0.0"], capture_output=True, text=True, timeout=30)
    check(r.returncode == 2 and "--token-file" in r.stderr, f"not loopback without a token: exit 2 ({r.stderr.strip()})")
    r = subprocess.run([vmcs, "serve", "--map-dir", os.path.join(src, "maps"), "--data-dir", data,
                        "--preload", "nowhere"], capture_output=True, text=True, timeout=30)
    check(r.returncode == 2 and "nowhere" in r.stderr, f"--preload of a missing map: exit 2 ({r.stderr.strip()})")

    server, port = start(data, port_file, "--preload", "forest", "--token-file", token_file)
    url = f"http://127.0.0.1:{port}"
    client = vmcs_client.Client(url, token="t0ken")
    check(client.health()["maps_loaded"] == 1, "health: forest preloaded")
    try:
        vmcs_client.Client(url).load_map("boxes")
        check(False, "no token: refused")
    except vmcs_client.ServiceError as e:
        check(e.status == 401, f"no token: 401 ({e.status})")

    # The client script as a user runs it.
    cli = [sys.executable, os.path.join(src, "scripts", "vmcs_client.py"), "--url", url, "--token-file", token_file]
    r = subprocess.run(cli + ["plan", "forest", "--from", "5,5,2", "--to", "90,90,5"], capture_output=True, text=True,
                       timeout=60)
    check(r.returncode == 0 and '"solved": true' in r.stdout, f"client plan: solved ({r.returncode} {r.stderr})")
    r = subprocess.run(cli + ["plan", "forest", "--from=-5,5,2", "--to", "90,90,5"], capture_output=True, text=True,
                       timeout=60)
    check(r.returncode == 2 and "from" in r.stderr, f"client plan from outside the map: exit 2 ({r.stderr.strip()})")
    scenario = os.path.join(tmp, "mission.yaml")
    with open(scenario, "w", encoding="utf-8") as f:
        f.write("world: {map: boxes}\nuvs: {count: 4}\nmission: {targets: 3}\ntime: {timeout_s: 20}\nseed: 2\n")
    csv = os.path.join(tmp, "ts.csv")
    r = subprocess.run(cli + ["mission", scenario, "--timeseries", csv], capture_output=True, text=True, timeout=120)
    check(r.returncode == 0 and '"state": "done"' in r.stdout and os.path.getsize(csv) > 0,
          f"client mission: done, time series written ({r.returncode} {r.stderr})")
    done_id = [line for line in r.stdout.splitlines() if line.startswith('  "id"')][0].split('"')[3]

    # SIGTERM while a long mission runs: exit 0, the mission interrupted (never done).
    long_id = client.submit_mission(
        "uvs: {count: 20}\nmission: {schedule: continuous, interval_s: 2}\n"
        "time: {timeout_s: 100000, sample_interval_s: 10, uv_sample_interval_s: 100}\n")
    for _ in range(200):
        if client.mission(long_id)["state"] == "running":
            break
        time.sleep(0.05)
    t0 = time.time()
    server.send_signal(signal.SIGTERM)
    rc = server.wait(timeout=60)
    err = server.stderr.read()
    check(rc == 0 and "stopped" in err, f"SIGTERM: exit 0 in {time.time() - t0:.1f} s ({rc}: {err.strip()[-200:]})")

    server, port = start(data, port_file, "--token-file", token_file)
    client = vmcs_client.Client(f"http://127.0.0.1:{port}", token="t0ken")
    check(client.mission(done_id)["state"] == "done", "after a restart: the finished mission is still done")
    state = client.mission(long_id)["state"]
    check(state == "interrupted", f"after a restart: the running one is interrupted ({state})")
    # Every route of the OpenAPI description is a route of the server (and no more is documented).
    with open(os.path.join(src, "docs", "service-openapi.yaml"), encoding="utf-8") as f:
        spec = yaml.safe_load(f)
    for path, ops in spec["paths"].items():
        concrete = path.replace("{id}", done_id).replace("{name}", "nosuchmap")
        for method in (m for m in ops if m in ("get", "post", "delete")):
            r = client.session.request(method.upper(), client.url + concrete, data="{}", timeout=60,
                                       headers={"Content-Type": "application/json"})
            no_route = r.status_code == 404 and r.json().get("error", {}).get("field") == "path"
            check(not no_route, f"OpenAPI {method.upper()} {path} is served ({r.status_code})")
    server.send_signal(signal.SIGINT)
    check(server.wait(timeout=60) == 0, "SIGINT: exit 0")

    # No flags but a port: the shipped maps, missions in vmcs-serve/ of the working folder (printed).
    home = os.path.join(tmp, "home")
    os.makedirs(home)
    if os.path.exists(port_file):
        os.remove(port_file)
    r = subprocess.run([vmcs, "serve", "--port", "0"], cwd=home, capture_output=True, text=True, timeout=30,
                       env={**os.environ, "VMCS_DATA_DIR": os.path.join(tmp, "no-share")})
    check(r.returncode == 2 and "--map-dir" in r.stderr and "no-share" in r.stderr,
          f"no --map-dir and no shipped maps: exit 2 naming where it looked ({r.returncode}: {r.stderr.strip()})")
    plain = subprocess.Popen([vmcs, "serve", "--port", "0", "--port-file", port_file], cwd=home,
                             stderr=subprocess.PIPE, text=True)
    started.append(plain)
    for _ in range(300):
        if os.path.exists(port_file) or plain.poll() is not None:
            break
        time.sleep(0.05)
    check(os.path.exists(port_file), "no --map-dir, no --data-dir: vmcs serve starts")
    if os.path.exists(port_file):
        with open(port_file, encoding="utf-8") as f:
            plain_client = vmcs_client.Client(f"http://127.0.0.1:{int(f.read())}")
        plain_client.load_map("forest")
        answer = plain_client.plan("forest", (5, 5, 2), (90, 90, 5))
        check(answer.get("solved") is True, f"... and answers a plan on the shipped forest ({answer.get('status')})")
        check(os.path.isfile(os.path.join(home, "vmcs-serve", "missions.sqlite")),
              "... with its missions database in vmcs-serve/ of the working folder")
        plain.send_signal(signal.SIGTERM)
        plain.wait(timeout=60)
        err = plain.stderr.read()
        check(os.path.join(home, "vmcs-serve") in err and os.path.join("maps") in err,
              f"... and says where its maps and missions are ({err.splitlines()[0] if err else ''})")

print("FAILED: " + "; ".join(failures) if failures else "all passed")
sys.exit(1 if failures else 0)
