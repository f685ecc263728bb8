"""500 slow-loris connections held against the server while ordinary clients (wrk, keep-alive)
fetch patches.

Each slow-loris connection sends a request line and then one header line a second, never the
blank line that ends the header; when the server closes it (its header timeout, 10 s), it is
opened again at once, so 500 are open all the time.

Passes when (none of these is a timing, so CI asserts them):
- the server holds all of them: its own gauge (spherelet_http_connections in /metrics, sampled
  twice a second) counts >= 500 slow-loris + 16 ordinary + 1 sampling connections at every sample
  but those in the second after the server closed a batch at its header timeout (while they are
  being reopened), and all 500 are open at the end;
- every ordinary request is answered 200 with the right body: wrk's Lua checks each response's
  body against the bytes of the same patch fetched before the attack (the patch is named by the
  response's ETag), and the count checked must equal wrk's count of requests;
- the server closes every slow-loris connection, none more than 5 s past its header timeout;
- the server still serves after (/healthz, and a patch with its right body), and the whole run
  ends within DURATION + 60 s.
The ordinary clients' p99 is printed as a figure; it is held to its bar (<= 50 ms) only with
--p99-bar (what slowloris.sh passes unless --ci): latency depends on the machine's load.

Usage: python3 slowloris.py PORT NAMES WORK [SECONDS] [--p99-bar] (slowloris.sh starts the server).
"""

import http.client
import os
import selectors
import socket
import subprocess
import sys
import time

args = [a for a in sys.argv[1:] if not a.startswith("--")]
P99_BAR = "--p99-bar" in sys.argv
PORT, NAMES, WORK = int(args[0]), args[1], args[2]
DURATION = int(args[3]) if len(args) > 3 else 20
HOLD = 500
ORDINARY = 16
P99_LIMIT_MS = 50.0
HEADER_TIMEOUT = 10.0
DEADLINE = time.monotonic() + DURATION + 60
if DURATION < HEADER_TIMEOUT + 6:
    sys.exit("slowloris: SECONDS must be at least %d (past the header timeout)" % (HEADER_TIMEOUT + 6))
failures = []


def fail(why):
    print("slowloris: FAIL: " + why)
    failures.append(why)


def get(conn, path):
    conn.request("GET", path)
    r = conn.getresponse()
    return r.status, r.read()


# The right bodies, fetched before the attack; wrk's Lua reads them back by patch name.
names = [n.strip() for n in open(NAMES) if n.strip()]
bodies_dir = os.path.join(WORK, "bodies")
os.makedirs(bodies_dir, exist_ok=True)
conn = http.client.HTTPConnection("127.0.0.1", PORT, timeout=10)
right = {}
for name in sorted(set(names)):
    status, body = get(conn, "/v1/patch/" + name)
    if status != 200 or not body:
        sys.exit("slowloris: FAIL: before the attack /v1/patch/%s answered %d" % (name, status))
    right[name] = body
    with open(os.path.join(bodies_dir, name), "wb") as f:
        f.write(body)
conn.close()
lua = os.path.join(WORK, "slowloris.lua")
with open(lua, "w") as f:
    f.write("""
local names, right = {}, {}
for line in io.lines("%(names)s") do
  names[#names + 1] = line
  local file = io.open("%(bodies)s/" .. line, "rb")
  right[line] = file:read("*a")
  file:close()
end
local i = 0
checked, wrong = 0, 0
request = function()
  i = i + 1
  return wrk.format("GET", "/v1/patch/" .. names[(i %% #names) + 1])
end
-- The ETag is "DIGEST-NAME" (server/src/router.cpp), so each answer says which patch it holds.
response = function(status, headers, body)
  checked = checked + 1
  local name = (headers["ETag"] or ""):match('^"[^-]*%%-(.*)"$')
  if status ~= 200 or name == nil or right[name] ~= body then wrong = wrong + 1 end
end
local threads = {}
setup = function(thread) threads[#threads + 1] = thread end
done = function(summary, latency, requests)
  local c, w = 0, 0
  for _, t in ipairs(threads) do c = c + t:get("checked"); w = w + t:get("wrong") end
  io.write(string.format("bodies: %%d checked, %%d wrong, %%d requests\\n", c, w,
                         summary.requests))
end
""" % {"names": NAMES, "bodies": bodies_dir})

sel = selectors.DefaultSelector()
opened = {}  # socket -> [opened at, last line sent at, request line sent]
lifetimes = []
closed_at = []  # when the client saw the server close a slow-loris connection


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


def server_connections(sampler):
    status, text = get(sampler, "/metrics")
    for line in text.decode().splitlines():
        if line.startswith("spherelet_http_connections "):
            return int(float(line.split()[1]))
    return None


for _ in range(HOLD):
    open_one()
wrk = subprocess.Popen(["wrk", "-t1", "-c%d" % ORDINARY, "-d%ds" % (DURATION - 4), "--latency",
                        "-s", lua, "http://127.0.0.1:%d" % PORT], stdout=subprocess.PIPE,
                       text=True)
time.sleep(0.5)
sampler = http.client.HTTPConnection("127.0.0.1", PORT, timeout=10)
samples = []  # (time, connections at the server)
next_sample = time.monotonic()
end = time.monotonic() + DURATION
while (time.monotonic() < end or wrk.poll() is None) and time.monotonic() < DEADLINE:
    for key, _ in sel.select(timeout=0.1):
        s = key.fileobj
        try:
            data = s.recv(4096)
        except (ConnectionError, BlockingIOError):
            data = b""
        if not data:  # closed by the server (perhaps after a 4xx)
            closed(s)
            closed_at.append(time.monotonic())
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
    if now >= next_sample and wrk.poll() is None and now < end - 1:
        samples.append((now, server_connections(sampler)))
        next_sample = now + 0.5
if wrk.poll() is None:
    wrk.kill()
    fail("wrk did not finish within %d s" % (DURATION + 60))
held_at_end = len(opened)
reopened = len(lifetimes)
for s in list(opened):
    closed(s)
out = wrk.communicate()[0]
print(out)

# The server held them all, but in the second after it closed a batch (they are being reopened).
need = HOLD + ORDINARY + 1
steady = [(t, n) for t, n in samples if not any(0 <= t - c <= 1.0 for c in closed_at)]
short = [n for _, n in steady if n is None or n < need]
if len(steady) < len(samples) // 2:
    fail("only %d of %d samples were clear of a reopening" % (len(steady), len(samples)))
if short:
    fail("the server held fewer than %d connections at %d of %d samples (lowest %s)"
         % (need, len(short), len(steady), min(short, key=lambda n: n or 0)))
if held_at_end != HOLD:
    fail("only %d slow-loris connections were open at the end" % held_at_end)
# The header timeout works: the server closed every one of the first 500, and none lived much past
# the timeout (the 5 s allow for a busy machine; without the timeout they would live the whole
# window, DURATION s).
longest = max(lifetimes) if lifetimes else 0.0
if reopened < HOLD:
    fail("the server closed only %d of the %d slow-loris connections" % (reopened, HOLD))
if longest > HEADER_TIMEOUT + 5:
    fail("a slow-loris connection lived %.1f s" % longest)

checked = [line.split() for line in out.splitlines() if line.startswith("bodies:")]
if "Socket errors" in out or "Non-2xx" in out:
    fail("the ordinary clients saw errors")
if not checked:
    fail("wrk printed no body count")
else:
    c, w, n = int(checked[0][1]), int(checked[0][3]), int(checked[0][5])
    if w or c != n or c == 0:
        fail("%d ordinary answers checked of %d requests, %d not 200 with the right body" % (c, n, w))

p99 = None
for line in out.splitlines():
    parts = line.split()
    if len(parts) == 2 and parts[0] == "99%":
        v = parts[1]
        p99 = float(v[:-2]) if v.endswith("ms") else float(v[:-2]) / 1000 if v.endswith("us") \
            else float(v[:-1]) * 1000
if p99 is None:
    fail("wrk printed no p99")
elif P99_BAR and p99 > P99_LIMIT_MS:
    fail("ordinary p99 %.2f ms > %.0f ms" % (p99, P99_LIMIT_MS))

# Still serving after the attack, the same bytes.
after = http.client.HTTPConnection("127.0.0.1", PORT, timeout=10)
status, _ = get(after, "/healthz")
probe = names[0]
pstatus, body = get(after, "/v1/patch/" + probe)
if status != 200 or pstatus != 200 or body != right[probe]:
    fail("after the attack /healthz answered %d and /v1/patch/%s %d (%s body)"
         % (status, probe, pstatus, "right" if body == right[probe] else "wrong"))

if not failures:
    low = min(n for _, n in steady)
    print("slowloris: PASS: %d slow-loris connections held (the server counted >= %d connections "
          "at all %d steady samples, lowest %d; %d closed by the server at its header timeout and "
          "reopened, the longest lived %.1f s); %d ordinary answers, each 200 with the right body; "
          "still serving after" % (HOLD, need, len(steady), low, reopened, longest, c))
print("slowloris: figure: the %d ordinary keep-alive clients' p99 %s ms (bar %.0f ms, %s)"
      % (ORDINARY, "%.2f" % p99 if p99 is not None else "?", P99_LIMIT_MS,
         "asserted" if P99_BAR else "not asserted: a latency figure"))
sys.exit(1 if failures else 0)
