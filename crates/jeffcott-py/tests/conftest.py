"""Shared helpers: the `jeffcott` binary the Python results are compared with."""

import csv
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import textwrap
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def _binary():
    """$JEFFCOTT_BIN, else $CARGO_TARGET_DIR/release/jeffcott, else target/release/jeffcott."""
    if os.environ.get("JEFFCOTT_BIN"):
        return pathlib.Path(os.environ["JEFFCOTT_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = target / "release" / "jeffcott"
    if exe.exists():
        return exe
    found = shutil.which("jeffcott")
    return pathlib.Path(found) if found else exe


@pytest.fixture(scope="session")
def cli():
    """Run the command line: cli(*args) -> CompletedProcess (text)."""
    exe = _binary()
    if not exe.exists():
        pytest.fail(
            f"the jeffcott binary is not at {exe}: build it (cargo build --release -p "
            "jeffcott-cli) or set JEFFCOTT_BIN"
        )

    def run(*args, check=True):
        r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"jeffcott {' '.join(map(str, args))}: {r.stderr}")
        return r

    return run


def read_csv(path):
    """A CSV file as (header, rows of str)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def read_json(path):
    with open(path) as f:
        return json.load(f)


def num(s):
    """A CSV field as the command line wrote it: empty is NaN (no value)."""
    return float("nan") if s == "" else float(s)


def seconds_to_stop_on_sigint(tmp_path, call, wait_before, what):
    """Run the Python expression `call` (a long jeffcott call) in a child interpreter, send
    it SIGINT `wait_before` seconds after it started, and return the seconds it took to
    end with KeyboardInterrupt (a test failure if it ends otherwise or not within 30 s).
    The child restores Python's SIGINT handler: a test run started in the background of a
    shell without job control inherits SIGINT ignored, and Python then installs no handler
    (the call would run to its end)."""
    script = tmp_path / "long_call.py"
    script.write_text(textwrap.dedent("""
        import signal, sys, numpy as np, jeffcott
        signal.signal(signal.SIGINT, signal.default_int_handler)
        print("start", flush=True)
        try:
            {call}
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("finished", flush=True)
    """).format(call=call))
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(wait_before)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        rc = p.wait(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail(f"{what} did not stop within 30 s of SIGINT")
    waited = time.monotonic() - t0
    assert rc == 3 and p.stdout.read().strip() == "interrupted"
    return waited
