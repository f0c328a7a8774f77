"""An independent RDT client: PyPI NetFT (2.0.1) reads the sensor at argv[1] (port 49152, which
NetFT fixes). Prints one JSON line: a single measurement, then a short stream's last one, as
the raw counts NetFT unpacks (`!IIIiiiiii`), then stops the stream."""
import json
import sys

import NetFT

s = NetFT.Sensor(sys.argv[1])
s.sock.settimeout(5.0)
one = s.getMeasurement()
s.startStreaming(handler=False)
stream = [s.receive() for _ in range(50)]
s.stopStreaming()
print(json.dumps({"one": one, "stream_last": stream[-1], "stream_n": len(stream)}))
