"""What ``playmates view`` costs while a real session runs, and how late its page is.

    python benchmarks/view_session.py [--strategy switch-sides] [--budget 4] [--rtf 1.5]
                                      [--screenshot docs/img/view/session.png]

One two-robot session on simulated hardware (playmates.session, 13 processes), with the view
beside it as ``playmates demo --view`` starts it and a headless chromium showing its page the
whole time. Printed:

- the view's CPU (its own getrusage, from /stats) against the whole graph's (getrusage of the
  reaped children, the view's share taken out), per wall second: the ratio is the baseline;
- from the page: for every interaction record, the time from the view receiving it to the page
  having drawn it (page draw time minus the view's receive time, one clock: the same host);
- the view's messages in, updates and bytes out, frames encoded.

With --screenshot, the page after the learner's interaction --screenshot-at (the README's
picture) and, beside it as ``*-end.png``, as the session ends.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "tests"))


def _stats(url: str) -> dict:
    with urllib.request.urlopen(url + "stats", timeout=5) as reply:
        return json.loads(reply.read())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--strategy", default="switch-sides")
    parser.add_argument("--setting", default="act50-obj25")
    parser.add_argument("--budget", type=int, default=4)
    parser.add_argument("--rtf", type=float, default=1.5)
    parser.add_argument("--seed", type=int, default=2)
    parser.add_argument("--screenshot", default="", help="PNG of the page during the session (and *-end.png)")
    parser.add_argument("--screenshot-at", type=int, default=3, help="after the learner's interaction N (default 3)")
    args = parser.parse_args()

    from playmates.session import SessionConfig, run_session
    from playmates.view.process import ViewProcess
    from support.browser import chromium, save_page

    domain = 100 + os.getpid() % 50
    state = Path(tempfile.mkdtemp(prefix="playmates-bench-view-session-"))
    config = SessionConfig(setting=args.setting, strategy=args.strategy, budget=args.budget, batch=1,
                           seed=args.seed, rtf=args.rtf, domain_id=domain, state_dir=str(state),
                           sim_dir=str(state / "sim"), timeout=900)
    view = ViewProcess(domain, [config.learner, config.partner], state / "view.log")
    url = view.wait_url()
    print(f"view at {url}; session in {state}")
    with chromium(width=1500, height=1100) as browser:
        browser.get(url)
        started = time.monotonic()
        before = _stats(url)
        shot_due: list[float] = []

        def on_event(kind: str, data: dict) -> None:
            if kind in ("interaction", "demonstration", "model"):
                print(f"  {kind}: {data.get('sequence', data.get('version', ''))}", flush=True)
            if kind == "interaction" and data["sequence"] == args.screenshot_at:
                shot_due.append(time.monotonic() + 4.0)  # the robot on its way home, the model retrained
            if args.screenshot and shot_due and time.monotonic() > shot_due[0]:
                time.sleep(0.5)  # the page draws what just arrived
                save_page(browser, args.screenshot)
                print(f"screenshot: {args.screenshot}", flush=True)
                shot_due[0] = float("inf")

        result = run_session(config, on_event)
        wall = time.monotonic() - started
        time.sleep(1.5)  # the last updates reach the page
        after = _stats(url)
        received = browser.execute_script("return window.playmatesView.received")
        if args.screenshot:
            end = save_page(browser, Path(args.screenshot).with_name(Path(args.screenshot).stem + "-end.png"))
            print(f"screenshot: {end}")
    last = view.stop()
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    view_cpu = after["cpu_s"]  # all of the view's life; the graph's below excludes it
    graph_cpu = children.ru_utime + children.ru_stime - view_cpu
    during = after["cpu_s"] - before["cpu_s"]
    lags = [r["shown"] / 1000 - r["rx"] for r in received]
    print(f"\nsession: {'completed' if result.completed else 'INCOMPLETE'}, {len(result.interactions)} + "
          f"{len(result.demonstrations)} interactions, recall {result.recall:.2f}, {wall:.0f} s wall, "
          f"{result.sim_time:.0f} s sim")
    print(f"view: {last}")
    print("| process | CPU s | CPU per wall s |")
    print("|---|---|---|")
    print(f"| the graph (13 processes, baseline) | {graph_cpu:.1f} | {graph_cpu / wall:.2f} |")
    print(f"| the view, one page open | {during:.1f} | {during / wall:.3f} |")
    print(f"view / graph: {during / graph_cpu:.3f}")
    print(f"view: {after['messages_in'] - before['messages_in']} messages in, {after['updates_sent']} updates, "
          f"{after['bytes_sent'] / 1e6:.1f} MB to the page, {after['frames_encoded']} frames encoded")
    if lags:
        print(f"view receive -> page drawn, {len(lags)} records: p50 {1e3 * np.percentile(lags, 50):.1f} ms, "
              f"p95 {1e3 * np.percentile(lags, 95):.1f} ms, max {1e3 * max(lags):.1f} ms")
    return 0 if result.completed else 1


if __name__ == "__main__":
    sys.exit(main())
