"""Run a command, pass its output through as it comes, and never stay silent for long.

    python3 tools/heartbeat.py "make test: cargo tests" -- cargo test --release --workspace

After SILENCE seconds without output it prints "[label] still running: N s" (a cargo crate that
compiles for a minute, a test that simulates for twenty seconds); at the end it prints the time the
command took and passes its exit status on. The standard library only: it runs before the venv is
built."""

import os
import select
import subprocess
import sys
import time

SILENCE = 10.0   # s without output before a heartbeat line


def run(label, command):
    start = time.monotonic()
    # Python children write through a pipe now: unbuffered, so their progress lines come when said.
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env)
    out = sys.stdout.buffer
    at_line_start = True
    last = start
    while True:
        ready, _, _ = select.select([proc.stdout], [], [], max(0.0, last + SILENCE - time.monotonic()))
        now = time.monotonic()
        if ready:
            chunk = os.read(proc.stdout.fileno(), 65536)
            if not chunk:
                break
            out.write(chunk)
            at_line_start = chunk.endswith(b"\n")
        else:
            # on a line of its own, also inside pytest's row of dots
            gap = "" if at_line_start else "\n"
            out.write(f"{gap}[{label}] still running: {now - start:.0f} s\n".encode())
            at_line_start = True
        out.flush()
        last = now
    status = proc.wait()
    verdict = "done" if status == 0 else f"FAILED (exit status {status})"
    gap = "" if at_line_start else "\n"
    out.write(f"{gap}[{label}] {verdict} in {time.monotonic() - start:.0f} s\n".encode())
    out.flush()
    return status


def main(argv):
    if len(argv) < 3 or argv[1] != "--":
        sys.exit('usage: python3 tools/heartbeat.py "label" -- command [args...]')
    return run(argv[0], argv[2:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
