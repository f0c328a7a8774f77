#!/usr/bin/env python3
"""An independent CANopen master for `saac emulate`: PyPI canopen, through python-can's
socketcand interface, loads profiles/cia402-joint.eds, reads the identity by SDO, checks
every readable object of the EDS against the drive's SDO answer, brings one drive through
the CiA 402 states to OPERATION ENABLED with BaseNode402, sets cyclic synchronous
position, and sends SYNC without a counter at 200 Hz for 2 s with the target position in
RPDO1 (also every 5 ms). It records every TPDO1 (statusword, position actual) and prints
JSON for the Rust test to judge (tests/canopen_python_peer.rs).

usage: canopen_peer.py --host 127.0.0.1 --port PORT --eds profiles/cia402-joint.eds --node 1
"""

import argparse
import json
import math
import sys
import time

import canopen
from canopen.profiles.p402 import BaseNode402

PERIOD_S = 0.005
# Values the drive changes as it runs, or takes from the run's profile (a DCF would say).
RUNTIME = {(0x1017, 0), (0x6041, 0), (0x6064, 0), (0x606C, 0), (0x607A, 0), (0x2001, 0)}


def readable(var):
    return "r" in var.access_type or var.access_type == "const"


def variables(od):
    for obj in od.values():
        if isinstance(obj, canopen.objectdictionary.ODVariable):
            yield obj
        else:
            for sub in obj.values():
                yield sub


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", required=True)
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--eds", required=True)
    ap.add_argument("--node", type=int, default=1)
    ap.add_argument("--amplitude", type=int, default=20000, help="counts of the target's sine")
    a = ap.parse_args()

    network = canopen.Network()
    network.connect(interface="socketcand", host=a.host, port=a.port, channel="can0")
    out = {}
    try:
        node = BaseNode402(a.node, a.eds)
        network.add_node(node)
        node.nmt.wait_for_heartbeat(timeout=5)
        node.nmt.state = "PRE-OPERATIONAL"
        out["identity"] = {
            "device_type": node.sdo[0x1000].raw,
            "vendor_id": node.sdo[0x1018][1].raw,
            "product_code": node.sdo[0x1018][2].raw,
            "revision": node.sdo[0x1018][3].raw,
            "serial": node.sdo[0x1018][4].raw,
            # Segmented upload: the name is longer than 4 bytes.
            "name": node.sdo[0x1008].raw,
        }
        checked, mismatched = 0, []
        for var in variables(node.object_dictionary):
            if not readable(var) or (var.index, var.subindex) in RUNTIME:
                continue
            got = node.sdo.upload(var.index, var.subindex)
            want = var.encode_raw(var.default)
            checked += 1
            if got != want:
                mismatched.append([hex(var.index), var.subindex, got.hex(), want.hex()])
        out["eds_checked"] = checked
        out["eds_mismatched"] = mismatched
        # A missing object is refused with its abort code.
        try:
            node.sdo.upload(0x2345, 0)
            out["missing_abort"] = None
        except canopen.SdoAbortedError as e:
            out["missing_abort"] = e.code

        # The F/T node (16) on the same footing: its identity and TPDO mapping by SDO,
        # read without an EDS.
        sensor = canopen.RemoteNode(16, canopen.ObjectDictionary())
        network.add_node(sensor)
        out["sensor"] = {
            "device_type": int.from_bytes(sensor.sdo.upload(0x1000, 0), "little"),
            "product_code": int.from_bytes(sensor.sdo.upload(0x1018, 2), "little"),
            "tpdo1_cob_id": int.from_bytes(sensor.sdo.upload(0x1800, 1), "little"),
            "tpdo1_map": [
                int.from_bytes(sensor.sdo.upload(0x1A00, s), "little")
                for s in range(1, sensor.sdo.upload(0x1A00, 0)[0] + 1)
            ],
        }

        node.setup_402_state_machine()
        out["rpdo1"] = [[hex(v.index), v.length] for v in node.rpdo[1]]
        out["tpdo1"] = [[hex(v.index), v.length] for v in node.tpdo[1]]
        out["supported_modes"] = node.sdo[0x6502].raw
        node.op_mode = "CYCLIC SYNCHRONOUS POSITION"
        out["op_mode"] = node.op_mode
        node.sdo[0x60C2][1].raw = 5
        node.sdo[0x60C2][2].raw = -3

        records = []
        node.tpdo[1].add_callback(
            lambda m: records.append(
                [time.monotonic(), m["Statusword"].raw, m["Position actual value"].raw]
            )
        )
        node.nmt.state = "OPERATIONAL"
        network.sync.start(PERIOD_S)  # canopen's SYNC: COB-ID 0x80, no data
        if node.tpdo[1].wait_for_reception(1.0) is None:
            sys.exit("no TPDO1 after SYNC")
        start = node.tpdo[1]["Position actual value"].raw
        out["start"] = start
        # The target is where the drive is before it is enabled: no jump.
        node.rpdo[1]["Target position"].raw = start
        node.rpdo[1]["Controlword"].raw = 0x0006
        node.rpdo[1].start(PERIOD_S)
        states = [node.state]
        node.state = "OPERATION ENABLED"
        states.append(node.state)
        out["states"] = states

        sent = []
        t0 = time.monotonic()
        n = int(2.0 / PERIOD_S)
        m = n - 40
        peak = start + a.amplitude
        for i in range(n):
            # A half-cosine move up by the amplitude, then a hold at the top: a move the
            # servo can follow (about 90 counts a period at most).
            target = start + round(a.amplitude * (1 - math.cos(math.pi * min(i, m) / m)) / 2)
            node.rpdo[1]["Target position"].raw = target
            sent.append([time.monotonic(), target])
            time.sleep(max(0.0, t0 + (i + 1) * PERIOD_S - time.monotonic()))
        network.sync.stop()
        node.rpdo[1].stop()
        # The answers to the last SYNCs are still on their way.
        time.sleep(0.2)
        out["sent"] = sent
        out["records"] = list(records)
        out["final_position"] = records[-1][2] if records else None
        out["final_target"] = sent[-1][1]
        out["peak"] = peak
        out["final_state"] = node.state
        node.nmt.state = "PRE-OPERATIONAL"
    finally:
        network.disconnect()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
