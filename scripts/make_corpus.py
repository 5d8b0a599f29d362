#!/usr/bin/env python3
"""Makes the map corpus (vmcs.corpus): clouds written and converted with `vmcs map convert`.

    scripts/make_corpus.py OUT [--vmcs build/bin/vmcs] [--only corridor pillars ...]
"""
from vmcs_command import run

if __name__ == "__main__":
    raise SystemExit(run("vmcs.corpus"))
