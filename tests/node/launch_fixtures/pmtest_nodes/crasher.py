"""Prints a few lines, then exits with the code in argv[1] after argv[2] seconds."""

import os
import sys
import time

code = int(sys.argv[1]) if len(sys.argv) > 1 else 3
delay = float(sys.argv[2]) if len(sys.argv) > 2 else 0.5
print(f"up pid={os.getpid()}", flush=True)
time.sleep(delay)
print("opening /dev/video0", flush=True)
print("fatal: camera unplugged", file=sys.stderr, flush=True)
sys.exit(code)
