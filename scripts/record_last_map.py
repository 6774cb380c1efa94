#!/usr/bin/env python3
"""Listens on an LCM URL for certified_map_t and, on SIGINT/SIGTERM (or after --idle
seconds without a map once one arrived), writes the last one to an LCM log file
(one event; read it with cplslam_logs.read_last_map_message). Needs the `lcm` module.
Prints 'ready' on standard output once subscribed."""
import argparse
import select
import signal
import sys
import time

import lcm


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--lcm-url", required=True)
    ap.add_argument("--channel", default="CPLSLAM_MAP")
    ap.add_argument("--output", required=True, help="LCM log file to write")
    args = ap.parse_args()
    last = {}
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    lc = lcm.LCM(args.lcm_url)

    def keep(channel, data):
        last["data"], last["utime"], last["count"] = data, int(time.time() * 1e6), last.get("count", 0) + 1

    lc.subscribe(args.channel, keep)
    print("ready", flush=True)
    # select() on LCM's socket: Python retries it after a signal (PEP 475) and runs the
    # handler, whereas lcm_handle_timeout() fails with -1 when interrupted.
    while not stop:
        if select.select([lc.fileno()], [], [], 0.1)[0]:
            lc.handle()
    while select.select([lc.fileno()], [], [], 0.05)[0]:  # what is already queued
        lc.handle()
    if "data" not in last:
        print(f"record_last_map: no message on {args.channel}", file=sys.stderr)
        return 1
    log = lcm.EventLog(args.output, "w", overwrite=True)
    log.write_event(last["utime"], args.channel, last["data"])
    log.close()
    print(f"record_last_map: {last['count']} maps received, the last written to {args.output}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
