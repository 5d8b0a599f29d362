"""A soak of the planning service with its memory sampled from outside (docs/performance.md).

Starts ``vmcs serve`` on loopback (optionally under heaptrack), runs ``vmcs bench --service
--soak SECONDS`` against it, samples the server's resident set (``/proc/PID/status`` VmRSS)
every ``--every`` seconds, stops the server with SIGTERM and writes

* ``OUT/soak.json``: the samples, the bench's own report and ``summary()`` of the samples;
* ``OUT/soak-rss.png`` (with ``--plot``): RSS over time, the warm-up shaded;
* ``OUT/heaptrack.vmcs.*.zst`` (with ``--heaptrack``): the heap profile, for ``heaptrack_print``.

Usage: python3 scripts/vmcs_soak.py --vmcs build/bin/vmcs --seconds 600 -o OUT [--heaptrack] [--plot]

Importable: ``summary(samples, warm_s)`` is the arithmetic the docs quote (growth since the
start and since the end of the warm-up, and the least-squares slope after it in MB/minute).
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

__all__ = ["summary", "rss_kib", "server_pid", "heap_samples", "run", "plot"]


def rss_kib(pid):
    """The resident set of process @pid in KiB (VmRSS), or None once it has gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError):
        return None
    return None


def _children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(c) for c in f.read().split()]
    except FileNotFoundError:
        return []


def server_pid(root_pid, name="vmcs"):
    """The pid of the @name process at or below @root_pid (heaptrack runs the server as its child)."""
    todo = [root_pid]
    while todo:
        pid = todo.pop(0)
        try:
            with open(f"/proc/{pid}/comm") as f:
                if f.read().strip() == name:
                    return pid
        except FileNotFoundError:
            continue
        todo.extend(_children(pid))
    return None


def summary(samples, warm_s):
    """Growth of @samples, a list of (seconds since start, RSS KiB), judged as the bench does.

    Returns a dict: start/warm/end/peak in MB (10^6 bytes), the growth fractions since the
    start and since the first sample at or after @warm_s, and the least-squares slope of the
    samples after the warm-up in MB per minute (None with fewer than two such samples).
    """
    if not samples:
        raise ValueError("no RSS samples")
    if warm_s < 0:
        raise ValueError(f"warm_s must be >= 0, got {warm_s}")
    mb = [(t, kib * 1024 / 1e6) for t, kib in samples]
    start, end = mb[0][1], mb[-1][1]
    after = [(t, m) for t, m in mb if t >= warm_s]
    warm = after[0][1] if after else end
    slope = None
    if len(after) >= 2:
        n = len(after)
        mt = sum(t for t, _ in after) / n
        mm = sum(m for _, m in after) / n
        sxx = sum((t - mt) ** 2 for t, _ in after)
        if sxx > 0:
            slope = 60.0 * sum((t - mt) * (m - mm) for t, m in after) / sxx
    return {"rss_start_mb": start, "rss_warm_mb": warm, "rss_end_mb": end,
            "rss_peak_mb": max(m for _, m in mb),
            "growth_since_start": (end - start) / start, "growth_since_warm_up": (end - warm) / warm,
            "slope_after_warm_up_mb_per_min": slope, "samples": len(mb), "warm_s": warm_s}


def heap_samples(profile, every_s=5.0, massif=None):
    """The live heap over time from a heaptrack profile: [(seconds since the server started, bytes)].

    Runs ``heaptrack_print -M`` (a massif-format export with the heap size at each snapshot)
    and keeps the largest size in each @every_s window, so a transient peak is not lost.
    """
    massif = massif or profile + ".massif"
    subprocess.run(["heaptrack_print", "-f", profile, "--print-peaks", "0", "--print-leaks", "0",
                    "--print-allocators", "0", "--print-temporary", "0",
                    "--massif-detailed-freq", "0", "-M", massif],
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    windows, t = {}, None
    with open(massif) as f:
        for line in f:
            if line.startswith("time="):
                t = float(line[5:])
            elif line.startswith("mem_heap_B=") and t is not None:
                k = int(t // every_s)
                windows[k] = max(windows.get(k, 0), int(line[11:]))
    os.remove(massif)
    return [(round(k * every_s, 3), b) for k, b in sorted(windows.items())]


def wait_for_port(path, proc, timeout_s):
    """The port `vmcs serve --port-file @path` (the process @proc) wrote, once it is there; raises
    RuntimeError if the server exits first or writes nothing within @timeout_s seconds."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if os.path.exists(path) and os.path.getsize(path) > 0:
            with open(path) as f:
                text = f.read().strip()
            if text.isdigit():
                return int(text)
        if proc.poll() is not None:
            raise RuntimeError(f"vmcs serve exited with {proc.returncode} before writing its port")
        time.sleep(0.1)
    raise RuntimeError(f"vmcs serve wrote no port to {path} within {timeout_s} s")


def run(vmcs, seconds, out, map_dir, every_s=5.0, heaptrack=False, batch=20, seed=1, requests=250):
    """Runs one soak; returns the dict written to OUT/soak.json."""
    os.makedirs(out, exist_ok=True)
    data = tempfile.mkdtemp(prefix="vmcs-soak-data-")
    port_file = os.path.join(data, "port")
    cmd = [vmcs, "serve", "--map-dir", map_dir, "--data-dir", data, "--port", "0", "--port-file", port_file]
    if heaptrack:
        cmd = ["heaptrack", "-o", os.path.join(out, "heaptrack.vmcs")] + cmd
    with open(os.path.join(out, "serve.log"), "w") as serve_log:
        proc = subprocess.Popen(cmd, stdout=serve_log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        port = wait_for_port(port_file, proc, 120.0)
        name = os.path.basename(vmcs)[:15]  # /proc/PID/comm: the first 15 characters
        pid = server_pid(proc.pid, name)
        if pid is None:
            raise RuntimeError("cannot find the vmcs serve process")
        samples, stop = [], threading.Event()
        t0 = time.monotonic()

        def sample():
            while not stop.is_set():
                kib = rss_kib(pid)
                if kib is not None:
                    samples.append((round(time.monotonic() - t0, 3), kib))
                stop.wait(every_s)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        bench_json = os.path.join(out, "bench.json")
        bench = subprocess.run([vmcs, "bench", "--service", "--port", str(port), "--map",
                                os.path.join(map_dir, "forest.bt"), "--batch", str(batch), "--seed", str(seed),
                                "--requests", str(requests),
                                "--soak", str(seconds), "--json", bench_json],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        stop.set()
        sampler.join()
        if bench.returncode != 0:
            raise RuntimeError(f"vmcs bench exited with {bench.returncode}: {bench.stderr.strip()[-500:]}")
        with open(bench_json) as f:
            report = json.load(f)
        # The soak phase began after the plan and batch phases: judge it from its own start.
        soak_start = max(0.0, samples[-1][0] - seconds) if samples else 0.0
        soak_samples = [(round(t - soak_start, 3), k) for t, k in samples if t >= soak_start]
        warm = min(0.5 * seconds, max(10.0, 0.2 * seconds))
        result = {"command": cmd, "seconds": seconds, "every_s": every_s, "port": port,
                  "samples_s_kib": samples, "soak_samples_s_kib": soak_samples,
                  "summary": summary(soak_samples, warm), "bench": report}
    finally:
        if proc.poll() is None:
            pid = server_pid(proc.pid, os.path.basename(vmcs)[:15])
            if pid is not None:
                os.kill(pid, signal.SIGTERM)  # the server first: heaptrack then writes its profile
            else:
                os.killpg(proc.pid, signal.SIGTERM)  # the whole session (the wrapper and its child)
            try:
                proc.wait(timeout=120)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        subprocess.run(["rm", "-rf", data], check=False)
    if heaptrack:
        profiles = sorted(p for p in os.listdir(out) if p.startswith("heaptrack.vmcs"))
        if profiles:
            heap = heap_samples(os.path.join(out, profiles[-1]), every_s)
            result["heap_samples_s_bytes"] = heap
            result["soak_heap_samples_s_bytes"] = [(round(t - soak_start, 3), b) for t, b in heap if t >= soak_start]
    with open(os.path.join(out, "soak.json"), "w") as f:
        json.dump(result, f, indent=1)
    return result


def plot(results, png, labels=None):
    """RSS over soak time of one result or several (one line each, labelled), as a PNG; with a
    second panel of the live heap where the results have heaptrack's samples."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if isinstance(results, dict):
        results = [results]
    labels = labels or [None] * len(results)
    heap = any(r.get("soak_heap_samples_s_bytes") for r in results)
    fig, axes = plt.subplots(1, 2 if heap else 1, figsize=(10.0 if heap else 6.4, 3.4), squeeze=False)
    rss_ax = axes[0][0]
    for r, label in zip(results, labels):
        s = r["soak_samples_s_kib"]
        slope = r["summary"]["slope_after_warm_up_mb_per_min"]
        text = (label + ": " if label else "") + (f"{slope:+.3f} MB/min after warm-up" if slope is not None else "")
        rss_ax.plot([t / 60 for t, _ in s], [k * 1024 / 1e6 for _, k in s], lw=1.2, label=text)
        if heap and r.get("soak_heap_samples_s_bytes"):
            h = r["soak_heap_samples_s_bytes"]
            axes[0][1].plot([t / 60 for t, _ in h], [b / 1e6 for _, b in h], lw=1.2, label=label)
    panels = [(rss_ax, "server RSS (MB)")] + ([(axes[0][1], "live heap, heaptrack (MB)")] if heap else [])
    for ax, ylabel in panels:
        ax.axvspan(0, results[0]["summary"]["warm_s"] / 60, color="0.92", label="warm-up")
        ax.set_xlabel("soak time (min)")
        ax.set_ylabel(ylabel)
        ax.set_ylim(bottom=0)
        ax.legend(loc="lower right", fontsize=8)
    fig.suptitle(f"vmcs serve under vmcs bench --service --soak {results[0]['seconds']:g}", fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--vmcs", default="build/bin/vmcs", help="the vmcs binary (default build/bin/vmcs)")
    p.add_argument("--seconds", type=float, default=600.0, help="soak seconds (default 600)")
    p.add_argument("--every", type=float, default=5.0, help="seconds between RSS samples (default 5)")
    p.add_argument("--map-dir", default="maps", help="the server's --map-dir; forest.bt is planned in (default maps)")
    p.add_argument("--batch", type=int, default=20, help="the bench's --batch (default 20)")
    p.add_argument("--seed", type=int, default=1, help="the bench's --seed (default 1)")
    p.add_argument("--requests", type=int, default=250,
                   help="the bench's --requests per client before the soak (default 250)")
    p.add_argument("--heaptrack", action="store_true", help="run the server under heaptrack")
    p.add_argument("--plot", action="store_true", help="also write OUT/soak-rss.png")
    p.add_argument("--replot", nargs="+", metavar="LABEL=SOAK.json",
                   help="no soak: draw OUT/soak-rss.png from earlier soak.json files, one line each")
    p.add_argument("-o", "--out", required=True, help="output folder (created)")
    a = p.parse_args(argv)
    if a.replot:
        results, labels = [], []
        for item in a.replot:
            label, _, path = item.rpartition("=")
            try:
                with open(path) as f:
                    results.append(json.load(f))
            except (OSError, ValueError) as e:
                print(f"vmcs_soak.py: --replot: {path}: {e}", file=sys.stderr)
                return 2
            labels.append(label or None)
        os.makedirs(a.out, exist_ok=True)
        plot(results, os.path.join(a.out, "soak-rss.png"), labels)
        return 0
    if a.seconds <= 0 or a.every <= 0:
        print("vmcs_soak.py: --seconds and --every: expected > 0", file=sys.stderr)
        return 2
    if not os.access(a.vmcs, os.X_OK):
        print(f"vmcs_soak.py: --vmcs: {a.vmcs} is not an executable (build first, or pass its path)", file=sys.stderr)
        return 2
    if not os.path.isfile(os.path.join(a.map_dir, "forest.bt")):
        print(f"vmcs_soak.py: --map-dir: {a.map_dir} holds no forest.bt (expected the project's maps/)",
              file=sys.stderr)
        return 2
    r = run(os.path.abspath(a.vmcs), a.seconds, a.out, a.map_dir, a.every, a.heaptrack, a.batch, a.seed, a.requests)
    if a.plot:
        plot(r, os.path.join(a.out, "soak-rss.png"))
    print(json.dumps(r["summary"], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
