"""500 slow-loris connections held against the server while ordinary clients (wrk, keep-alive)
fetch patches; passes when the ordinary clients' p99 is <= 50 ms with no errors, and no
slow-loris connection outlives the server's header timeout (10 s) by more than 2 s.

Each slow-loris connection sends a request line and then one header line a second, never the
blank line that ends the header; when the server closes it, it is opened again at once, so 500
are open all the time. Usage: python3 slowloris.py PORT LUA [SECONDS] (scripts/reliability/
slowloris.sh starts the server)."""

import selectors
import socket
import subprocess
import sys
import time

PORT, LUA = int(sys.argv[1]), sys.argv[2]
DURATION = int(sys.argv[3]) if len(sys.argv) > 3 else 20
HOLD = 500
P99_LIMIT_MS = 50.0
HEADER_TIMEOUT = 10.0

sel = selectors.DefaultSelector()
opened = {}  # socket -> (opened at, last line sent at)
lifetimes = []


def open_one():
    s = socket.socket()
    s.setblocking(False)
    try:
        s.connect(("127.0.0.1", PORT))
    except BlockingIOError:
        pass
    sel.register(s, selectors.EVENT_READ)
    opened[s] = [time.monotonic(), 0.0, False]


def closed(s):
    sel.unregister(s)
    lifetimes.append(time.monotonic() - opened.pop(s)[0])
    s.close()


for _ in range(HOLD):
    open_one()
wrk = subprocess.Popen(["wrk", "-t1", "-c16", "-d%ds" % (DURATION - 4), "--latency", "-s", LUA,
                        "http://127.0.0.1:%d" % PORT], stdout=subprocess.PIPE, text=True)
time.sleep(0.2)
end = time.monotonic() + DURATION
while time.monotonic() < end or wrk.poll() is None:
    for key, _ in sel.select(timeout=0.1):
        s = key.fileobj
        try:
            data = s.recv(4096)
        except (ConnectionError, BlockingIOError):
            data = b""
        if not data:  # closed by the server (perhaps after a 4xx)
            closed(s)
            if time.monotonic() < end:
                open_one()
    now = time.monotonic()
    for s, state in list(opened.items()):
        if now - state[1] >= 1.0:
            line = b"X-Slow: 1\r\n" if state[2] else b"GET /v1/info HTTP/1.1\r\nHost: x\r\n"
            try:
                s.send(line)
                state[1], state[2] = now, True
            except (BlockingIOError, ConnectionError, OSError):
                pass
held_at_end = len(opened)
reopened = len(lifetimes)
for s in list(opened):
    closed(s)
out = wrk.communicate()[0]
print(out)

p99 = None
for line in out.splitlines():
    parts = line.split()
    if len(parts) == 2 and parts[0] == "99%":
        v = parts[1]
        p99 = float(v[:-2]) if v.endswith("ms") else float(v[:-2]) / 1000 if v.endswith("us") \
            else float(v[:-1]) * 1000
ok = True
if p99 is None or "Socket errors" in out or "Non-2xx" in out:
    print("slowloris: FAIL: the ordinary clients saw errors")
    ok = False
elif p99 > P99_LIMIT_MS:
    print("slowloris: FAIL: ordinary p99 %.2f ms > %.0f ms" % (p99, P99_LIMIT_MS))
    ok = False
longest = max(lifetimes)
if longest > HEADER_TIMEOUT + 2:
    print("slowloris: FAIL: a slow-loris connection lived %.1f s" % longest)
    ok = False
if held_at_end < HOLD * 0.95:
    print("slowloris: FAIL: only %d slow-loris connections were open at the end" % held_at_end)
    ok = False
if ok:
    print("slowloris: PASS: %d slow-loris connections held (%d closed by the server at its header "
          "timeout and reopened; the longest lived %.1f s) while 16 ordinary keep-alive clients "
          "got p99 %.2f ms" % (HOLD, reopened, longest, p99))
sys.exit(0 if ok else 1)
