"""Prints its command line as JSON, then waits for SIGINT: shows what the launcher passed."""

import json
import os
import signal
import sys
import time

# The prints are inside the try: a SIGINT sent as soon as the last line is read may arrive
# before this process has run another bytecode (a test saw it, under load).
try:
    print("ARGV " + json.dumps(sys.argv[1:]), flush=True)
    print("ENV ROS_AUTOMATIC_DISCOVERY_RANGE=" + os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", ""), flush=True)
    print("ENV FASTRTPS_DEFAULT_PROFILES_FILE=" + os.environ.get("FASTRTPS_DEFAULT_PROFILES_FILE", ""), flush=True)
    print("ENV ROS_DOMAIN_ID=" + os.environ.get("ROS_DOMAIN_ID", ""), flush=True)
    print("ENV PM_EXTRA=" + os.environ.get("PM_EXTRA", ""), flush=True)
    while True:
        time.sleep(0.05)
except KeyboardInterrupt:
    print("stopping on SIGINT", flush=True)
signal.signal(signal.SIGINT, signal.SIG_DFL)
sys.exit(0)
