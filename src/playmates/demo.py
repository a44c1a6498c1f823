"""``playmates demo``: the main job. Jimmy learns from Jenny, both on simulated hardware.

Starts the whole two-robot graph (each node its own process) and the simulated hardware,
prints each interaction as the robots report it, and at the end the model Jimmy learned, scored
by his learner node against the world's ground truth, and what he would do to make a sound.
Jimmy's strategy is one of Table 6, or a switcher that picks one of them before every
interaction (docs/learning.md); each interaction line then names the strategy it chose. With
--view, `playmates view` runs beside the session and the demo prints the page's address.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from tqdm import tqdm

from playmates.session import SessionConfig, SessionError, action_text, run_session
from playmates.strategies import STRATEGIES
from playmates.switching import SWITCHERS, split_label
from playmates.view.process import ViewProcess

DEFAULTS = SessionConfig(setting="act3-obj50", strategy="blind-mimicking", budget=8, rtf=1.5)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo", help="run the main job: Jimmy learns from Jenny on simulated hardware",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
               "  playmates demo                                  the default session\n"
               "  playmates demo --strategy stimulus-enhancement --setting act50-obj25\n"
               "  playmates demo --budget 4 --rtf 3               shorter and faster\n"
               "  playmates demo --strategy switch-sides --view   a switching learner, watched in the browser\n"
               "The nodes' own log lines go to <state-dir>/launch.log, the view's to <state-dir>/view.log.\n"
               "A name or number that makes no session is refused before anything starts; a node that\n"
               "keeps dying stops the session with its last lines; Ctrl-C or SIGTERM stops every process\n"
               "the demo started.")
    p.add_argument("--setting", default=DEFAULTS.setting,
                   help="the world's setting, Sect. 6.2 (default %(default)s; see playmates sim --list-settings)")
    p.add_argument("--strategy", default=DEFAULTS.strategy,
                   help=f"Jimmy's exploration strategy: one of Table 6 ({', '.join(STRATEGIES)}) "
                        f"or a switcher ({', '.join(SWITCHERS)}); default %(default)s")
    p.add_argument("--partner-behaviour", default=DEFAULTS.partner_behaviour,
                   help="Jenny's demonstration policy (default %(default)s: she always shows the goal)")
    p.add_argument("--budget", type=int, default=DEFAULTS.budget, help="interactions each (default %(default)s)")
    p.add_argument("--seed", type=int, default=DEFAULTS.seed, help="seed of the robots' choices")
    p.add_argument("--rtf", type=float, default=DEFAULTS.rtf,
                   help="real-time factor of the simulated hardware (default %(default)s)")
    p.add_argument("--domain-id", type=int, default=None,
                   help="ROS_DOMAIN_ID for the graph (default: $ROS_DOMAIN_ID or 0; DDS stays on loopback)")
    p.add_argument("--state-dir", default="", help="journals, session files and the log (default: a new temp dir)")
    p.add_argument("--timeout", type=float, default=900.0, help="give up after this many seconds")
    p.add_argument("--batch", type=int, default=None,
                   help="Jimmy's learner trains after every this many interactions (default: once, at the "
                   "end; with --view after every one, so that the page shows the model grow)")
    p.add_argument("--view", action="store_true",
                   help="also start `playmates view` on the session and print the page's address")
    p.add_argument("--view-host", default="127.0.0.1",
                   help="with --view: address of the page (default 127.0.0.1; 0.0.0.0 opens it to the LAN)")
    p.add_argument("--view-port", type=int, default=8377, help="with --view: TCP port (default %(default)s; 0: any free one)")
    p.set_defaults(func=main)


def _say(line: str) -> None:
    tqdm.write(line)


def _hold(url: str) -> None:
    """On a terminal, keep the page up (the session's final state) until Ctrl-C."""
    if not sys.stdin.isatty() or not sys.stdout.isatty():
        return
    print(f"The page stays at {url} with the session's final state; Ctrl-C closes it.")
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        print()


def main(args: argparse.Namespace) -> int:
    budget = args.budget
    batch = args.batch if args.batch is not None else (1 if args.view else max(1, budget))
    if batch < 1:
        raise SessionError(f"--batch must be at least 1, got {batch}")
    if args.view and not 0 <= args.view_port <= 65535:
        raise SessionError(f"--view-port {args.view_port} is not a TCP port (0-65535; 0 picks a free one)")
    domain = args.domain_id if args.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    config = SessionConfig(
        setting=args.setting, strategy=args.strategy, partner_behaviour=args.partner_behaviour,
        budget=budget, batch=batch, seed=args.seed, rtf=args.rtf, domain_id=domain,
        state_dir=args.state_dir, timeout=args.timeout)
    config.check()  # bad names and numbers are refused before anything starts, with the choices
    config.state_dir = config.state_dir or tempfile.mkdtemp(prefix="playmates-demo-")
    print(f"playmates demo: Jimmy ({config.strategy}) learns from Jenny ({config.partner_behaviour}) "
          f"in setting {config.setting}, {config.budget} interactions each, simulated hardware at "
          f"{config.rtf:g}x real time")
    print(f"  node logs: {config.state_dir}/launch.log   (starting the graph...)")
    view = None
    if args.view:
        Path(config.state_dir).mkdir(parents=True, exist_ok=True)
        view = ViewProcess(config.domain_id, [config.learner, config.partner], Path(config.state_dir) / "view.log",
                           host=args.view_host, port=args.view_port)
        try:
            print(f"  live view: {view.wait_url()}   (open it in a browser)")
        except KeyboardInterrupt:
            view.stop()
            raise
    try:
        return _run(config, view)
    finally:
        if view is not None:
            print(view.stop())


def _run(config: SessionConfig, view: ViewProcess | None) -> int:
    bar = tqdm(total=config.budget, desc="Jimmy's interactions", unit="interaction", leave=False,
               disable=None)  # no bar when the output is not a terminal
    started = time.monotonic()

    def on_event(kind: str, data: dict[str, Any]) -> None:
        t = time.monotonic() - started
        if kind == "interaction":
            bar.update(1)
            switcher, chosen = split_label(data["strategy"])
            _say(f"[{t:6.1f} s] Jimmy #{data['sequence']}{f' ({chosen})' if switcher else ''}: "
                 f"{action_text(data)} on {data['object_id']} -> {'SOUND' if data['sound'] else 'silence'}")
        elif kind == "demonstration":
            _say(f"[{t:6.1f} s]   Jenny shows #{data['sequence']} ({data['demonstration'] or 'demo'}): "
                 f"{action_text(data)} on {data['object_id']} -> {'SOUND' if data['sound'] else 'silence'}")
        elif kind == "failure":
            _say(f"[{t:6.1f} s]   ! {data['text']}")
        elif kind == "model":
            _say(f"[{t:6.1f} s]   Jimmy's learner trained model v{data['version']} on {data['examples']} "
                 f"interactions ({data['positives']} with sound)")

    try:
        result = run_session(config, on_event)
    finally:
        bar.close()
    model, decision = result.model, result.decision
    print()
    if not result.completed:
        print(f"The session did not complete ({len(result.interactions)} of {config.budget} interactions); "
              f"see {result.log_path}")
        for failure in result.failures[-5:]:
            print(f"  {failure}")
        return 1
    print(f"Done in {result.wall_time:.0f} s: Jimmy made {len(result.interactions)} interactions "
          f"({sum(r['sound'] for r in result.interactions)} with sound) and watched "
          f"{len(result.demonstrations)} of Jenny's.")
    if model.get("test_cases"):
        print(f"His model v{model['version']} ({model['classifier']}) over all {model['test_cases']} "
              f"object-action pairs of {config.setting}: recall {model['recall']:.2f}, "
              f"accuracy {model['accuracy']:.2f}, correct decision {model['correct_decision']:.0%}")
    if decision.get("valid"):
        params = " ".join(f"{k}={v}" for k, v in sorted(decision["parameters"].items(),
                                                        key=lambda kv: (kv[0] == "distance", kv[0])))
        conf = decision["confidence"]
        print(f"Asked to make a sound, he would: {decision['action_type']} {params} on "
              f"{decision['object_id']}" + ("" if math.isnan(conf) else f" (confidence {conf:.2f})"))
    else:
        print("Asked to make a sound, he knows no way yet (no pair is predicted to sound).")
    if view is not None:
        _hold(view.url)
    return 0
