#!/usr/bin/env python3
"""An independent Foxglove WebSocket client (PyPI `websockets`) for saac's live view.

Usage:
  python3 tests/python/live_peer.py collect ws://HOST:PORT OUT.json
      One client checks serverInfo and advertise, subscribes to /saac/cycle and
      /saac/event and reads until the server closes (the run ended). A second client
      subscribes too, then stops reading (a tiny receive buffer, its transport paused):
      the server must drop it. Writes what both saw to OUT.json.
  python3 tests/python/live_peer.py compare OUT.json LOG.mcap
      The live messages against the run's log (PyPI `mcap`): every live /saac/cycle
      payload equals the log's message of the same log time, byte for byte and decoded.

Prints one summary line; exits 0 when sound, 1 on the first failure (2: usage, modules).
"""

import asyncio
import json
import socket
import struct
import sys

try:
    import websockets
    from websockets.asyncio.client import connect
except ImportError as e:
    print(f"live_peer: missing Python module ({e}); pip install websockets", file=sys.stderr)
    sys.exit(2)

SUBPROTOCOL = "foxglove.websocket.v1"
# The Foxglove SDK's name for the protocol; the server must accept it alone too.
SDK_SUBPROTOCOL = "foxglove.sdk.v1"
EXPECTED = {"/saac/cycle": "saac.Cycle", "/saac/event": "foxglove.Log"}
# The whole run and a margin; the run itself lasts --duration.
READ_LIMIT_S = 120.0


class CheckFailed(Exception):
    pass


def check(cond, message):
    if not cond:
        raise CheckFailed(message)


async def hello(ws):
    """serverInfo, then advertise; returns the channels by topic."""
    info = json.loads(await asyncio.wait_for(ws.recv(), 10))
    check(info.get("op") == "serverInfo", f"first message is not serverInfo: {info}")
    for key in ["name", "capabilities", "supportedEncodings", "metadata", "sessionId"]:
        check(key in info, f"serverInfo has no {key}: {info}")
    check(info["capabilities"] == [], f"capabilities {info['capabilities']}")
    adv = json.loads(await asyncio.wait_for(ws.recv(), 10))
    check(adv.get("op") == "advertise", f"second message is not advertise: {adv}")
    channels = {}
    for c in adv["channels"]:
        for key in ["id", "topic", "encoding", "schemaName", "schema", "schemaEncoding"]:
            check(key in c, f"channel has no {key}: {c}")
        check(c["encoding"] == "json" and c["schemaEncoding"] == "jsonschema", f"channel {c}")
        json.loads(c["schema"])  # a JSON schema
        channels[c["topic"]] = c
    return info, channels


async def subscribe(ws, channels):
    subs = [{"id": 10 + i, "channelId": channels[t]["id"]} for i, t in enumerate(sorted(EXPECTED))]
    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
    return {s["id"]: t for s, t in zip(subs, sorted(EXPECTED))}


def message_data(data):
    check(len(data) >= 13 and data[0] == 0x01, f"not a Message Data frame: {data[:16]!r}")
    sub, t = struct.unpack_from("<IQ", data, 1)
    return sub, t, data[13:]


async def collect(url, out_path):
    async with connect(url, subprotocols=[SUBPROTOCOL], max_size=None) as good:
        check(good.subprotocol == SUBPROTOCOL, f"subprotocol {good.subprotocol}")
        info, channels = await hello(good)
        check({t: channels[t]["schemaName"] for t in EXPECTED if t in channels} == EXPECTED,
              f"advertised {[(t, c['schemaName']) for t, c in channels.items()]}")
        by_sub = await subscribe(good, channels)

        # A client offering only the SDK's name: selected, and the same hello.
        async with connect(url, subprotocols=[SDK_SUBPROTOCOL], max_size=None) as sdk:
            check(sdk.subprotocol == SDK_SUBPROTOCOL, f"sdk client: subprotocol {sdk.subprotocol}")
            sdk_info, sdk_channels = await hello(sdk)
            check(sdk_info == info, f"sdk client: serverInfo {sdk_info}")
            sdk_seen = {"subprotocol": sdk.subprotocol,
                        "channels": {t: c["schemaName"] for t, c in sdk_channels.items()}}

        # The stuck client: a 4 KiB receive buffer and a paused transport once one message
        # waits (max_queue=1), and it never reads again until the end.
        raw = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        raw.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        host, port = url.removeprefix("ws://").rsplit(":", 1)
        raw.connect((host, int(port)))
        stuck_addr = "%s:%d" % raw.getsockname()
        stuck = await connect(url, sock=raw, subprotocols=[SUBPROTOCOL], max_queue=1, max_size=None)
        await hello(stuck)
        await subscribe(stuck, channels)

        live = {"/saac/cycle": [], "/saac/event": []}
        statuses = []
        try:
            async with asyncio.timeout(READ_LIMIT_S):
                async for m in good:
                    if isinstance(m, str):
                        statuses.append(m)
                        continue
                    sub, t, payload = message_data(m)
                    check(sub in by_sub, f"unknown subscription id {sub}")
                    live[by_sub[sub]].append([t, payload.decode()])
        except websockets.ConnectionClosed:
            pass
        # Now read what the stuck one was sent before the server let it go.
        stuck_n, stuck_closed = 0, False
        try:
            async with asyncio.timeout(10):
                async for m in stuck:
                    stuck_n += isinstance(m, bytes)
        except websockets.ConnectionClosed:
            stuck_closed = True
        except TimeoutError:
            pass
        stuck_closed = stuck_closed or stuck.state.name == "CLOSED"
    out = {
        "server_info": info,
        "channels": {t: c["schemaName"] for t, c in channels.items()},
        "cycles": live["/saac/cycle"],
        "events": live["/saac/event"],
        "statuses": statuses,
        "sdk_client": sdk_seen,
        "stuck_addr": stuck_addr,
        "stuck_received": stuck_n,
        "stuck_closed": stuck_closed,
    }
    with open(out_path, "w") as f:
        json.dump(out, f)
    return (f"collected {len(out['cycles'])} cycles, {len(out['events'])} events; "
            f"stuck client {stuck_addr} got {stuck_n} messages, closed {stuck_closed}")


def compare(live_path, log_path):
    try:
        from mcap.reader import make_reader
        import zstandard  # noqa: F401
    except ImportError as e:
        print(f"live_peer: missing Python module ({e}); pip install mcap zstandard", file=sys.stderr)
        sys.exit(2)
    with open(live_path) as f:
        live = json.load(f)
    logged = {"/saac/cycle": {}, "/saac/event": {}}
    schemas = {}
    with open(log_path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            schemas[channel.topic] = schema.name
            if channel.topic in logged:
                logged[channel.topic].setdefault(message.log_time, []).append(message.data.decode())
    for topic, name in EXPECTED.items():
        check(live["channels"].get(topic) == name == schemas.get(topic),
              f"{topic}: live schema {live['channels'].get(topic)}, log {schemas.get(topic)}")
    check(set(live["channels"]) == set(schemas), f"live topics {sorted(live['channels'])}, log {sorted(schemas)}")
    cycles = live["cycles"]
    check(len(cycles) > 0, "no live cycle")
    ns = []
    for t, payload in cycles:
        got = logged["/saac/cycle"].get(t)
        check(got is not None, f"live cycle at log time {t} is not in the log")
        check(payload in got, f"live cycle at {t} differs from the log's: {payload[:80]} vs {got[0][:80]}")
        check(json.loads(payload) == json.loads(got[0]), f"live cycle at {t} decodes differently")
        ns.append(json.loads(payload)["n"])
    check(ns == list(range(ns[0], ns[0] + len(ns))), "live cycles are not consecutive periods")
    for t, payload in live["events"]:
        check(payload in logged["/saac/event"].get(t, []), f"live event at {t} is not the log's: {payload}")
    return (f"ok {len(cycles)} live cycles (n {ns[0]}..{ns[-1]}) equal the log's, "
            f"{len(live['events'])} live events in the log")


def main():
    args = sys.argv[1:]
    try:
        if len(args) == 3 and args[0] == "collect":
            print(asyncio.run(collect(args[1], args[2])))
        elif len(args) == 3 and args[0] == "compare":
            print(compare(args[1], args[2]))
        else:
            print(__doc__, file=sys.stderr)
            sys.exit(2)
    except CheckFailed as e:
        print(f"FAIL {e}")
        sys.exit(1)


if __name__ == "__main__":
    main()
