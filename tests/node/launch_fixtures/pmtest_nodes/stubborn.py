"""Ignores SIGINT (and SIGTERM with --ignore-term): the launcher must escalate."""

import os
import signal
import sys
import time

signal.signal(signal.SIGINT, lambda *_: print("ignoring SIGINT", flush=True))
if "--ignore-term" in sys.argv:
    signal.signal(signal.SIGTERM, lambda *_: print("ignoring SIGTERM", flush=True))
print(f"up pid={os.getpid()}", flush=True)
while True:
    time.sleep(0.05)
