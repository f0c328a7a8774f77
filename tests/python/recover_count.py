#!/usr/bin/env python3
"""Read an unfinished MCAP (a killed run) the way recovering readers do: stream records
from the start with the PyPI `mcap` package until the data ends, and count what was
there. Prints `{"cycles": N, "last_n": n, "last_log_time_ns": t}` as JSON.

Usage: python3 tests/python/recover_count.py LOG.mcap
"""
import json
import sys

from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader


def main():
    channels = {}
    cycles = 0
    last_n = None
    last_t = None
    with open(sys.argv[1], "rb") as f:
        reader = StreamReader(f, skip_magic=False, emit_chunks=False)
        try:
            for record in reader.records:
                if isinstance(record, Channel):
                    channels[record.id] = record.topic
                elif isinstance(record, Message) and channels.get(record.channel_id) == "/saac/cycle":
                    last_n = json.loads(record.data)["n"]
                    last_t = record.log_time
                    cycles += 1
        except Exception as e:  # the cut: whatever the reader raises at the torn end
            print(f"stopped at the cut: {type(e).__name__}", file=sys.stderr)
    print(json.dumps({"cycles": cycles, "last_n": last_n, "last_log_time_ns": last_t}))


main()
