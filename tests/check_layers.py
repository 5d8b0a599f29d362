#!/usr/bin/python3
"""Fails when a header or source of one of swarm/'s parts includes a part it may not.

The parts (swarm/CMakeLists.txt) are libraries with their own include roots, so most wrong
includes do not compile; this check also covers what a part reaches through the libraries it
links (io reaches the scheme's headers through nothing, but a changed link line could open
that), and names the file and line.

Usage: check_layers.py SOURCE_DIR
"""
import pathlib
import re
import sys

# What each part may include besides itself (swarm/CMakeLists.txt's order).
ALLOWED = {
    "core": set(),
    "scheme": {"core"},
    "engine": {"core"},
    "mission": {"core", "scheme", "engine"},
    "io": {"core", "engine", "mission"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"vmcs/swarm/([a-z_0-9]+\.hpp)"')


def owners(swarm):
    """Header name -> the part that holds it."""
    out = {}
    for part in ALLOWED:
        for h in (swarm / part / "include" / "vmcs" / "swarm").glob("*.hpp"):
            out[h.name] = part
    return out


def violations(swarm):
    """(file, line number, included header, its part) of every include a part may not make."""
    where = owners(swarm)
    bad = []
    for part, allowed in ALLOWED.items():
        for f in sorted((swarm / part).rglob("*.[ch]pp")):
            for n, line in enumerate(f.read_text().splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                other = where.get(m.group(1))
                if other is None:
                    bad.append((f, n, m.group(1), "no part"))
                elif other != part and other not in allowed:
                    bad.append((f, n, m.group(1), other))
    return bad


def main(argv):
    if len(argv) != 2:
        print("usage: check_layers.py SOURCE_DIR", file=sys.stderr)
        return 2
    swarm = pathlib.Path(argv[1]) / "swarm"
    bad = violations(swarm)
    for f, n, header, other in bad:
        print(f"{f}:{n}: includes {header} ({other}), which its part may not include", file=sys.stderr)
    if not bad:
        print(f"swarm layers: {sum(1 for _ in swarm.rglob('*.[ch]pp'))} files include only the parts below them")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
