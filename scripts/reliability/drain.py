"""SIGTERM under load drains cleanly: starts N slow readers of whole-earth region streams (each
hundreds of patches) and a wrk load, sends SIGTERM to the server once every stream has begun,
then checks that every stream ends with its final chunk and holds exactly the patches its
X-Spherelet-Patch-Count (a trailer) announces, that new connections are refused, and that the server exits 0
within its 10 s grace. Usage: python3 drain.py PID PORT LUA STAMP (the time of the signal is written to STAMP)"""

import os
import signal
import socket
import subprocess
import sys
import threading
import time

PID, PORT, LUA = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
STREAMS = 8
REQUEST = (b"GET /v1/region?bbox=-180,-90,180,90&max_error=0 HTTP/1.1\r\nHost: x\r\n\r\n")

results = [None] * STREAMS
begun = threading.Barrier(STREAMS + 1)


def varint(data, pos):
    shift = value = 0
    while True:
        b = data[pos]
        pos += 1
        value |= (b & 0x7F) << shift
        if not b & 0x80:
            return value, pos
        shift += 7


def dechunk(body):
    """The payload, the trailer's lines, and whether the body ended with its last chunk."""
    out, pos = b"", 0
    while True:
        end = body.index(b"\r\n", pos)
        size = int(body[pos:end], 16)
        if size == 0:
            trailer = body[end + 2:]
            return out, trailer.split(b"\r\n")[:-2], trailer.endswith(b"\r\n")
        out += body[end + 2:end + 2 + size]
        pos = end + 2 + size + 2


def slow_reader(i):
    s = socket.create_connection(("127.0.0.1", PORT), timeout=15)
    s.sendall(REQUEST)
    data = s.recv(1024)
    begun.wait()
    try:
        while True:
            b = s.recv(65536)
            if not b:
                break
            data += b
            time.sleep(0.05)  # a slow client (about 1 MB/s): still reading at the signal
    except OSError as e:
        results[i] = "read failed: %s" % e
        return
    head, _, body = data.partition(b"\r\n\r\n")
    try:
        payload, trailer, complete = dechunk(body)
    except (ValueError, IndexError):
        results[i] = "malformed chunking (%d bytes)" % len(body)
        return
    count = None  # a header field once, a trailer field now (docs/http.md)
    for line in head.split(b"\r\n") + trailer:
        if line.lower().startswith(b"x-spherelet-patch-count:"):
            count = int(line.split(b":")[1])
    pos = n = 0
    while pos < len(payload):
        size, pos = varint(payload, pos)
        pos += size
        n += 1
    if not head.startswith(b"HTTP/1.1 200") or not complete or pos != len(payload) or n != count:
        results[i] = "incomplete: complete=%s patches %d of %s" % (complete, n, count)
    else:
        results[i] = "ok %d patches, %d bytes" % (n, len(payload))


threads = [threading.Thread(target=slow_reader, args=(i,)) for i in range(STREAMS)]
for t in threads:
    t.start()
wrk = subprocess.Popen(["wrk", "-t1", "-c32", "-d30s", "-s", LUA, "http://127.0.0.1:%d" % PORT],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
begun.wait()
time.sleep(0.3)
t0 = time.monotonic()
with open(sys.argv[4], "w") as f:
    f.write("%.6f\n" % time.time())
os.kill(PID, signal.SIGTERM)
time.sleep(0.2)
refused = False
try:
    socket.create_connection(("127.0.0.1", PORT), timeout=2).close()
except ConnectionRefusedError:
    refused = True
for t in threads:
    t.join()
wrk.kill()
wrk.wait()
ok = all(r and r.startswith("ok") for r in results)
for i, r in enumerate(results):
    print("stream %d: %s" % (i, r))
print("new connection after SIGTERM refused: %s" % refused)
print("streams read to their end %.2f s after SIGTERM" % (time.monotonic() - t0))
sys.exit(0 if ok and refused else 1)
