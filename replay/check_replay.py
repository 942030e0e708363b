#!/usr/bin/env python3
"""Open a run's replay.html in headless Chromium and check that it draws.

    python3 replay/check_replay.py out/condition1/replay.html

The page counts its own errors (uncaught exceptions and console errors) and,
after drawing its first frame, how many pixels differ from the background;
Chromium's --dump-dom gives the page as it then stands. The check fails if
the page did not get ready, logged an error, drew (almost) nothing, or has
no frames. Needs Debian's chromium (.ci/run installs it).
"""

import pathlib
import re
import subprocess
import sys
import tempfile

CHROMIUM = "chromium"
# the flags a sandboxed, offline root session needs, and software WebGL
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",
    "--window-size=1200,800",
    "--virtual-time-budget=15000",
]
WIDTH, HEIGHT = 1200, 800


def check(page: pathlib.Path) -> list[str]:
    with tempfile.TemporaryDirectory() as profile:
        done = subprocess.run(
            [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", "--dump-dom", page.resolve().as_uri()],
            capture_output=True,
            text=True,
            timeout=180,
        )
    body = re.search(r"<body([^>]*)>", done.stdout)
    if done.returncode != 0 or body is None:
        return [f"chromium exited {done.returncode} without a page: {done.stderr[-2000:]}"]
    attrs = dict(re.findall(r'data-([a-z-]+)="([^"]*)"', body.group(1)))
    problems = []
    if attrs.get("ready") != "1":
        problems.append(f"the page never got ready (its script did not run to the end): {attrs}")
    if attrs.get("errors", "0") != "0":
        problems.append(f"the page logged {attrs['errors']} error(s)")
    drawn = int(attrs.get("drawn-pixels", "0"))
    # the terrain and the robot cover far more than 2 % of the view
    if drawn < 0.02 * WIDTH * HEIGHT * 0.9:
        problems.append(f"the first frame drew {drawn} pixels off the background")
    if int(attrs.get("frames", "0")) < 2:
        problems.append(f"the page has {attrs.get('frames', 0)} frames")
    return problems


def main() -> int:
    if sys.argv[1:] in (["-h"], ["--help"]):
        print(__doc__)
        return 0
    if len(sys.argv) != 2 or sys.argv[1].startswith("-") or not pathlib.Path(sys.argv[1]).is_file():
        print(__doc__, file=sys.stderr)
        return 2
    page = pathlib.Path(sys.argv[1])
    problems = check(page)
    for p in problems:
        print(f"{page}: {p}", file=sys.stderr)
    if not problems:
        print(f"{page}: draws in headless Chromium, no error")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
