"""Runs until SIGINT, then says so and exits 0 (a well-behaved node)."""

import os
import time

print(f"up pid={os.getpid()}", flush=True)
try:
    while True:
        time.sleep(0.05)
except KeyboardInterrupt:
    print("got SIGINT", flush=True)
