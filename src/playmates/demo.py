"""``playmates demo``: the main job. Jimmy learns from Jenny, both on simulated hardware.

Starts the whole two-robot graph (each node its own process) and the simulated hardware,
prints each interaction as the robots report it, and at the end the model Jimmy learned, scored
by his learner node against the world's ground truth, and what he would do to make a sound.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from typing import Any

from tqdm import tqdm

from playmates.session import SessionConfig, action_text, run_session

DEFAULTS = SessionConfig(setting="act3-obj50", strategy="blind-mimicking", budget=8, rtf=1.5)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo", help="run the main job: Jimmy learns from Jenny on simulated hardware",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
               "  playmates demo                                  the default session\n"
               "  playmates demo --strategy stimulus-enhancement --setting act50-obj25\n"
               "  playmates demo --budget 4 --rtf 3               shorter and faster\n"
               "The nodes' own log lines go to <state-dir>/launch.log. A name or number that makes no\n"
               "session is refused before anything starts; a node that keeps dying stops the session with\n"
               "its last lines; Ctrl-C or SIGTERM stops every process the demo started.")
    p.add_argument("--setting", default=DEFAULTS.setting,
                   help="the world's setting, Sect. 6.2 (default %(default)s; see playmates sim --list-settings)")
    p.add_argument("--strategy", default=DEFAULTS.strategy,
                   help="Jimmy's exploration strategy, Table 6 (default %(default)s)")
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
    p.set_defaults(func=main)


def _say(line: str) -> None:
    tqdm.write(line)


def main(args: argparse.Namespace) -> int:
    config = SessionConfig(
        setting=args.setting, strategy=args.strategy, partner_behaviour=args.partner_behaviour,
        budget=args.budget, seed=args.seed, rtf=args.rtf, domain_id=args.domain_id,
        state_dir=args.state_dir, timeout=args.timeout)
    config.check()  # bad names and numbers are refused before anything starts
    config.state_dir = config.state_dir or tempfile.mkdtemp(prefix="playmates-demo-")
    print(f"playmates demo: Jimmy ({config.strategy}) learns from Jenny ({config.partner_behaviour}) "
          f"in setting {config.setting}, {config.budget} interactions each, simulated hardware at "
          f"{config.rtf:g}x real time")
    print(f"  node logs: {config.state_dir}/launch.log   (starting 13 processes...)")
    bar = tqdm(total=config.budget, desc="Jimmy's interactions", unit="interaction", leave=False,
               disable=None)  # no bar when the output is not a terminal
    started = time.monotonic()

    def on_event(kind: str, data: dict[str, Any]) -> None:
        t = time.monotonic() - started
        if kind == "interaction":
            bar.update(1)
            _say(f"[{t:6.1f} s] Jimmy #{data['sequence']}: {action_text(data)} on {data['object_id']}"
                 f" -> {'SOUND' if data['sound'] else 'silence'}")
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
    return 0
