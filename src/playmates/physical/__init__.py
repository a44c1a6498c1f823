"""The physical experiment of Sect. 6, run on the simulated hardware through the whole graph.

Four settings (Table 8's rows: poke always sounds or only one grasp does, all small objects or
only the small green one sound), two strategies (stimulus enhancement and blind mimicking),
a partner who always demonstrates the goal, 8 interactions per run, 5 runs each. Every run is a
real session of the two robots' graphs (playmates.session); the recall is what Jimmy's learner
node reports against the world's ground truth over the 72 test cases.
"""

from __future__ import annotations

#: Table 8 of the paper: recall (%) per setting, for stimulus enhancement and blind mimicking.
PAPER_TABLE8: dict[str, dict[str, float]] = {
    "act50-obj50": {"stimulus-enhancement": 70.0, "blind-mimicking": 100.0},
    "act50-obj25": {"stimulus-enhancement": 86.0, "blind-mimicking": 60.0},
    "act3-obj50": {"stimulus-enhancement": 0.0, "blind-mimicking": 100.0},
    "act3-obj25": {"stimulus-enhancement": 20.0, "blind-mimicking": 100.0},
}
ROW_LABELS = {
    "act50-obj50": "Act.:50%, Obj.:50%",
    "act50-obj25": "Act.:50%, Obj.:25%",
    "act3-obj50": "Act.:3%, Obj.:50%",
    "act3-obj25": "Act.:3%, Obj.:25%",
}
STRATEGIES = ("stimulus-enhancement", "blind-mimicking")
