#!/usr/bin/env python3
"""Runs the documented examples and fails where the docs and the program disagree (issue 39).

Usage: scripts/check_docs.py --vmcs build/bin/vmcs [--root .]

Checked today:

* **Outputs the docs show.** A fenced block (or a Markdown table) right after an HTML comment
  `<!-- check-output: COMMAND -->` in README.md or docs/*.md is what COMMAND prints (stdout and
  stderr, in order), line for line. COMMAND runs in a scratch folder holding links to the
  tree's maps/, python/, scripts/ and docs/; a leading `vmcs` is the binary given (so is
  `$VMCS`), `python3` is /usr/bin/python3 with the build's Python package (BUILD/python) on
  PYTHONPATH. What a `<!-- volatile: REGEX -->` comment just before the block matches (wall
  times, rates) is masked on both sides.
* **The service's examples.** Every `curl` line of docs/service.md's ```sh blocks, against a
  live `vmcs serve` (loopback, an ephemeral port, the source tree's maps/, a scratch data
  folder). Each request must get a status the docs allow: the statuses a line's comment names
  (`# 202 or 409`: any 3-digit number in the comment), else any 2xx. A pipeline (`| grep ...`)
  must also succeed as a whole. Lines are run in order, as a reader would paste them, from a
  scratch folder whose maps/ is the source tree's; `$T` (the token header) is left out (the
  server runs without --token-file); a comment saying `once done` makes the check wait for the
  mission the line names to end first (a reader polls, as the line before says).

Prints one line per example and exits 1 on any mismatch, 2 on bad usage.
"""
import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

from vmcs_soak import wait_for_port  # scripts/, beside this file


def sh_blocks(text):
    """The ```sh fenced blocks of a Markdown text, as lists of (line number, line)."""
    blocks, block, inside = [], None, False
    for n, line in enumerate(text.splitlines(), 1):
        if not inside and line.strip() == "```sh":
            inside, block = True, []
        elif inside and line.strip() == "```":
            inside = False
            blocks.append(block)
        elif inside:
            block.append((n, line))
    return blocks


def curl_commands(text):
    """The curl commands of @text's sh blocks: (line number, command with continuations joined,
    its trailing comment or '')."""
    out = []
    for block in sh_blocks(text):
        k = 0
        while k < len(block):
            n, line = block[k]
            joined = line
            while joined.rstrip().endswith("\\") and k + 1 < len(block):
                k += 1
                joined = joined.rstrip()[:-1] + " " + block[k][1].strip()
            k += 1
            if not joined.lstrip().startswith("curl "):
                continue
            command, comment = split_comment(joined)
            out.append((n, command.strip(), comment))
    return out


def split_comment(line):
    """A shell line and its trailing comment: the first # outside quotes that starts a word."""
    quote = None
    for i, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i], line[i + 1:].strip()
    return line, ""


def allowed_statuses(comment):
    """The HTTP statuses a comment names (3-digit numbers 100-599), or None: any 2xx."""
    found = {int(s) for s in re.findall(r"\b([1-5]\d\d)\b", comment)}
    return found or None


def runnable(command, port, pipeline):
    """@command as the check runs it: the server's port, no token header; curl writes the
    status after the body (-w), or in a pipeline fails on a status >= 400 (-f)."""
    command = command.replace("localhost:8080", f"127.0.0.1:{port}")
    command = command.replace('-H "$T" ', "")
    head, _, rest = command.partition("curl ")
    return head + ("curl -f " if pipeline else "curl -w '\\n%{http_code}\\n' ") + rest


OUTPUT_MARK = re.compile(r"^<!-- check-output: (.+?) -->\s*$")
VOLATILE_MARK = re.compile(r"^<!-- volatile: (.+?) -->\s*$")


def output_examples(text):
    """(line number, command, volatile regexes, expected lines) of each check-output block of @text."""
    lines = text.splitlines()
    out = []
    for i, line in enumerate(lines):
        m = OUTPUT_MARK.match(line)
        if not m:
            continue
        volatile, k = [], i + 1
        while k < len(lines) and (VOLATILE_MARK.match(lines[k]) or not lines[k].strip()):
            if VOLATILE_MARK.match(lines[k]):
                volatile.append(VOLATILE_MARK.match(lines[k]).group(1))
            k += 1
        if k < len(lines) and lines[k].startswith("|"):  # a Markdown table: its rows
            end = k
            while end < len(lines) and lines[end].startswith("|"):
                end += 1
            out.append((i + 1, m.group(1), volatile, lines[k:end]))
            continue
        if k >= len(lines) or not lines[k].startswith("```"):
            out.append((i + 1, m.group(1), volatile, None))  # no block follows: reported as a mismatch
            continue
        end = k + 1
        while end < len(lines) and not lines[end].startswith("```"):
            end += 1
        out.append((i + 1, m.group(1), volatile, lines[k + 1:end]))
    return out


def mask(lines, volatile):
    """@lines with what any of @volatile (regexes) matches replaced by '...'."""
    for v in volatile:
        lines = [re.sub(v, "...", line) for line in lines]
    return lines


def check_outputs(vmcs, root, say):
    """The check-output blocks of README.md and docs/*.md. Returns the mismatches."""
    files = [os.path.join(root, "README.md")] + sorted(
        os.path.join(root, "docs", f) for f in os.listdir(os.path.join(root, "docs")) if f.endswith(".md"))
    build_python = os.path.join(os.path.dirname(os.path.dirname(vmcs)), "python")
    env = {**os.environ, "PYTHONPATH": build_python, "PYTHONDONTWRITEBYTECODE": "1", "VMCS": vmcs}
    failures = []
    for path in files:
        with open(path, encoding="utf-8") as f:
            examples = output_examples(f.read())
        rel = os.path.relpath(path, root)
        for n, command, volatile, expected in examples:
            where = f"{rel}:{n}"
            if expected is None:
                failures.append(f"{where}: check-output with no fenced block after it")
                continue
            with tempfile.TemporaryDirectory(prefix="vmcs-check-docs-") as tmp:
                for d in ("maps", "python", "scripts", "docs"):
                    os.symlink(os.path.join(root, d), os.path.join(tmp, d))
                run = re.sub(r"^vmcs ", shlex.quote(vmcs) + " ", command)
                run = re.sub(r"^python3 ", "/usr/bin/python3 ", run)
                r = subprocess.run(["bash", "-c", run + " 2>&1"], cwd=tmp, env=env, capture_output=True, text=True,
                                   timeout=600)
            got = mask(r.stdout.rstrip("\n").splitlines(), volatile)
            want = mask(expected, volatile)
            good = r.returncode == 0 and got == want
            say(("ok   " if good else "FAIL ") + f"{where}: {command[:90]}")
            if not good:
                diff = [f"  docs: {w!r}\n  now:  {g!r}" for w, g in zip(want, got) if w != g]
                if len(want) != len(got):
                    diff.append(f"  {len(want)} lines in the docs, {len(got)} printed")
                failures.append(f"{where}: {command} (exit {r.returncode}) prints otherwise:\n" + "\n".join(diff[:6]))
    return failures


def check_service(vmcs, root, say):
    """The curl examples of docs/service.md against a live server. Returns the mismatches."""
    with open(os.path.join(root, "docs", "service.md"), encoding="utf-8") as f:
        commands = curl_commands(f.read())
    if not commands:
        return ["docs/service.md: no curl example found (expected ```sh blocks with curl lines)"]
    failures = []
    with tempfile.TemporaryDirectory(prefix="vmcs-check-docs-") as tmp:
        os.symlink(os.path.join(root, "maps"), os.path.join(tmp, "maps"))
        port_file = os.path.join(tmp, "port")
        server = subprocess.Popen([vmcs, "serve", "--map-dir", os.path.join(root, "maps"), "--data-dir",
                                   os.path.join(tmp, "data"), "--port", "0", "--port-file", port_file,
                                   "--preload", "forest"], stderr=subprocess.PIPE, text=True)
        try:
            try:
                port = wait_for_port(port_file, server, 30.0)
            except RuntimeError as e:
                return [f"{e}: {server.stderr.read() if server.poll() is not None else ''}"]
            for n, command, comment in commands:
                if "once done" in comment:
                    wait_done(port, command)
                pipeline = "|" in command
                ok_status = allowed_statuses(comment)
                r = subprocess.run(["bash", "-o", "pipefail", "-c", runnable(command, port, pipeline)], cwd=tmp,
                                   capture_output=True, text=True, timeout=120)
                if pipeline:  # curl -f fails the pipeline on a status >= 400; the pipeline's own exit decides
                    status = "pipeline exit " + str(r.returncode)
                    good = r.returncode == 0
                else:
                    lines = r.stdout.rstrip("\n").splitlines()
                    status = file_status(tmp, command) if re.search(r">\s*\S", command) else \
                        (int(lines[-1]) if lines and lines[-1].isdigit() else None)
                    good = r.returncode == 0 and status is not None and \
                        (status in ok_status if ok_status else 200 <= status < 300)
                say(("ok   " if good else "FAIL ") + f"docs/service.md:{n}: {command[:90]} -> {status}")
                if not good:
                    failures.append(f"docs/service.md:{n}: {command}: got {status} (exit {r.returncode}), "
                                    f"expected {sorted(ok_status) if ok_status else '2xx'}: "
                                    f"{(r.stdout + r.stderr).strip()[-300:]}")
        finally:
            server.terminate()
            try:
                server.wait(timeout=60)
            except subprocess.TimeoutExpired:
                server.kill()
    return failures


def file_status(cwd, command):
    """The status curl -w wrote after the body into the file a `> FILE` sends it to (the last line)."""
    m = re.search(r">\s*(\S+)", command)
    if not m:
        return None
    path = os.path.join(cwd, m.group(1))
    if not os.path.exists(path):
        return None
    with open(path, encoding="utf-8", errors="replace") as f:
        last = f.read().rstrip("\n").splitlines()[-1:]
    return int(last[0]) if last and last[0].isdigit() else None


def wait_done(port, command, timeout_s=120.0):
    """Polls the mission @command names (/v1/missions/ID) until it has ended."""
    m = re.search(r"/v1/missions/([A-Za-z0-9_-]+)", command)
    if not m:
        return
    end = time.time() + timeout_s
    while time.time() < end:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/v1/missions/{m.group(1)}", timeout=30) as r:
            if json.load(r)["state"] not in ("queued", "running", "cancelling"):
                return
        time.sleep(0.1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vmcs", required=True, help="the vmcs binary")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."),
                    help="the source tree (default: this script's)")
    a = ap.parse_args(argv)
    if not os.access(a.vmcs, os.X_OK):
        print(f"check_docs.py: --vmcs: {a.vmcs} is not an executable", file=sys.stderr)
        return 2
    if shutil.which("curl") is None:
        print("check_docs.py: curl not found; the docs' examples use it (scripts/deps-debian.txt installs it)",
              file=sys.stderr)
        return 2
    failures = check_outputs(os.path.abspath(a.vmcs), os.path.abspath(a.root), print)
    failures += check_service(os.path.abspath(a.vmcs), os.path.abspath(a.root), print)
    for f in failures:
        print("FAIL " + f, file=sys.stderr)
    print(f"check_docs: {len(failures)} mismatch(es)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
