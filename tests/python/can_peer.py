#!/usr/bin/env python3
"""An independent CAN peer for `saac emulate`: python-can's socketcand client (PyPI
python-can) starts the nodes, sends SYNC and RPDOs, receives the TPDOs, and cantools
(PyPI cantools) decodes every frame with profiles/aubo-i5.dbc. Checks what it can know by
itself (the joints follow the targets it sent, the tool's weight on the sensor) and prints
the decoded values as JSON for the Rust test to compare with what the emulator holds.

usage: can_peer.py --host 127.0.0.1 --port PORT --dbc profiles/aubo-i5.dbc
"""

import argparse
import json
import sys
import time

import can
import cantools

G = 9.80665
TOOL_MASS_KG = 0.8  # [arm.tool] mass_kg of profiles/aubo-i5-emulated.toml
NOISE_N = 0.05  # [sim.sensor] noise_n
WRIST_TURN_RAD = 0.1


def send(bus, db, name, **signals):
    m = db.get_message_by_name(name)
    bus.send(can.Message(arbitration_id=m.frame_id, data=m.encode(signals), is_extended_id=False))


def until(bus, done, seconds, on_frame):
    deadline = time.monotonic() + seconds
    while not done() and time.monotonic() < deadline:
        msg = bus.recv(0.1)
        if msg is not None and not msg.is_error_frame:
            on_frame(msg)
    return done()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", required=True)
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--dbc", required=True)
    a = ap.parse_args()
    db = cantools.database.load_file(a.dbc)
    heartbeats = {m.frame_id: m for m in db.messages if m.name.endswith("_Heartbeat")}
    bus = can.Bus(interface="socketcand", host=a.host, port=a.port, channel="can0")
    try:
        send(bus, db, "NMT", Command=1, Node=0)
        operational = set()

        def heartbeat(msg):
            m = heartbeats.get(msg.arbitration_id)
            if m is not None and str(m.decode(msg.data)["State"]) == "Operational":
                operational.add(m.name)

        if not until(bus, lambda: len(operational) == 7, 3.0, heartbeat):
            sys.exit(f"not every node came up: {sorted(operational)}")

        def sync_round(counter):
            got = {}

            def tpdo(msg):
                try:
                    m = db.get_message_by_frame_id(msg.arbitration_id)
                except KeyError:
                    return
                if not (m.name.endswith("_Actual") or m.name.startswith("FT_TPDO")):
                    return
                if len(msg.data) != m.length:
                    sys.exit(f"{m.name}: {len(msg.data)} bytes, the DBC says {m.length}")
                d = m.decode(msg.data, decode_choices=False, scaling=True)
                if d["SyncCounter"] == counter:
                    got[m.name] = d

            send(bus, db, "SYNC", Counter=counter)
            if not until(bus, lambda: len(got) == 9, 2.0, tpdo):
                sys.exit(f"SYNC {counter}: got only {sorted(got)}")
            return got

        first = sync_round(1)
        targets = [first[f"J{j}_Actual"]["Position"] for j in range(1, 7)]
        # Turn the wrist (joint 6) about the tool axis: the tool tip does not move.
        targets[5] += WRIST_TURN_RAD
        for j, q in enumerate(targets, start=1):
            send(bus, db, f"J{j}_Target", Position=q)
        second = sync_round(2)
        joints = [second[f"J{j}_Actual"]["Position"] for j in range(1, 7)]
        for j, (got, want) in enumerate(zip(joints, targets), start=1):
            if abs(got - want) > 1e-7 + 1e-12:
                sys.exit(f"joint {j} is at {got} rad, its target was {want}")
        for j in range(1, 7):
            if second[f"J{j}_Actual"]["Status"] & 1 != 1:
                sys.exit(f"joint {j} is not enabled")
        w = [
            second["FT_TPDO1"]["Fx"],
            second["FT_TPDO1"]["Fy"],
            second["FT_TPDO2"]["Fz"],
            second["FT_TPDO2"]["Tx"],
            second["FT_TPDO3"]["Ty"],
            second["FT_TPDO3"]["Tz"],
        ]
        # Pointing down in free space the sensor (z down the tool) carries the tool's
        # weight along +z: m g = 7.845 N, give or take the sensor's noise and a count.
        if abs(w[2] - TOOL_MASS_KG * G) > NOISE_N + 1e-4:
            sys.exit(f"Fz = {w[2]} N, the tool weighs {TOOL_MASS_KG * G} N")
        if max(abs(v) for v in (w[0], w[1], w[3], w[4], w[5])) > 1e-3:
            sys.exit(f"a pointing-down tool at rest has no other wrench: {w}")
        print(json.dumps({"counter": 2, "joints_rad": joints, "wrench": w, "targets": targets}))
    finally:
        bus.shutdown()


if __name__ == "__main__":
    main()
