"""A battery of malformed requests against a running server (scripts/reliability/malformed.sh
starts it with --web over a folder that has a secret file just outside it). Each case is sent on
a fresh connection, followed by a half-close; the server must answer it 4xx (or close without an
answer), within 5 s, with no 5xx, and never serve a byte of the secret. Cases that carry valid
requests before or after the bad part say which statuses those get. After every case the server
must still answer /healthz. Usage: python3 malformed.py PORT SECRET"""

import socket
import sys
import time

PORT, SECRET = int(sys.argv[1]), sys.argv[2].encode()
BAD = "4xx-or-close"  # the expectation of a malformed request


def get(target, version="1.1", headers=""):
    return ("GET %s HTTP/%s\r\nHost: 127.0.0.1\r\n%s\r\n" % (target, version, headers)).encode()


cases = []  # (category, description, bytes, expected statuses before the bad part)


def add(category, what, data, before=()):
    cases.append((category, what, data if isinstance(data, bytes) else data.encode(), list(before)))


# Bad triangle names (400 bad_name or 404 not_found).
for name in ["", "7", "007", "20", "99", "07-", "07-4", "07-0124", "07--01", "07-01-", "-07",
             "07-" + "0" * 30, "07-" + "1" * 29 + "0", "a7", "0a", "07-0x1", "%00", "07%00",
             "%zz", "%4", "07-01%", "07%2D01", "\xff\xfe", "07-01/02", "07-01?", "07 01",
             "07-01;x", "..%2f07", "07-0" * 40]:
    add("bad name", name, get("/v1/patch/" + name.replace(" ", "%20")))
# Bad numbers and parameters.
for q in ["lat=nan&lon=0", "lat=inf&lon=0", "lat=1e999&lon=0", "lat=0x10&lon=0", "lat=+1&lon=0",
          "lat=%201&lon=0", "lat=91&lon=0", "lat=0&lon=-181", "lat=&lon=0", "lat=0", "lon=0",
          "lat=0&lon=0&lat=1", "lat=0&lon=0&max_error=-1", "lat=0&lon=0&max_error=nan",
          "lat=0&lon=0&bogus=1", "lat=0&lon=0&=1", "lat", "lat=1,5&lon=0", "lat=1e-400x&lon=0",
          "lat=0&lon=0&max_error=1%"]:
    add("bad number", "elevation?" + q, get("/v1/elevation?" + q))
for q in ["bbox=1,2,3&max_error=1", "bbox=1,2,3,4,5&max_error=1", "bbox=0,10,1,5&max_error=1",
          "bbox=0,-91,1,1&max_error=1", "bbox=-181,0,1,1&max_error=1", "bbox=a,b,c,d&max_error=1",
          "bbox=0,0,1,1", "max_error=1", "bbox=0,0,1,1&max_error=-0.5",
          "bbox=0,0,1,1&max_error=1&have=-1", "bbox=0,0,1,1&max_error=1&have=inf",
          "bbox=,,,&max_error=1", "bbox=0,0,1,1&max_error=1&format=json",
          "bbox=0%2C0%2C1%2C1&max_error=1e309"]:
    add("bad number", "region?" + q, get("/v1/region?" + q))
add("bad number", "info?format=xml", get("/v1/info?format=xml"))
add("bad number", "patch max_error=nan", get("/v1/patch/07?max_error=nan"))
add("bad number", "healthz?x=1", get("/healthz?x=1"))
# Unknown or refused methods (405), and garbage in the method.
for m in ["POST", "PUT", "DELETE", "PATCH", "TRACE", "CONNECT", "PROPFIND", "FOO", "get", "G\x00T",
          "GE T", "\x16\x03\x01"]:
    add("method", m, "%s /v1/info HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n" % m)
# Oversized headers (431) and huge lines.
add("oversized", "17 KiB header value", get("/v1/info", headers="X-Big: %s\r\n" % ("a" * 17000)))
add("oversized", "3,000 small headers", get("/v1/info", headers="X-A: b\r\n" * 3000))
add("oversized", "20 KiB request line", get("/v1/info?" + "a" * 20000))
add("oversized", "20 KiB header name", get("/", headers="%s: 1\r\n" % ("N" * 20000)))
add("oversized", "1 MiB of header", get("/", headers="X: %s\r\n" % ("z" * (1 << 20))))
add("oversized", "8 KiB target (under the limit: a 4xx)", get("/v1/patch/" + "0" * 8000))
# Bodies on GET: too large (413), a bad length, bad chunking, a short body; a small well-formed
# body is read and dropped and the next pipelined request is still parsed as a request (no
# smuggling): expected 200 then 404, never the body taken for a request.
# The body limit is 1 MiB (ServerOptions::body_limit, for POST /v1/elevation's 10,000 points).
OVER = (1 << 20) + 4096
add("body", "Content-Length 1 MiB + 4 KiB", get("/v1/info", headers="Content-Length: %d\r\n" % OVER) +
    b"x" * OVER)
add("body", "chunked 1 MiB + 4 KiB", get("/v1/info", headers="Transfer-Encoding: chunked\r\n") +
    b"%x\r\n" % OVER + b"x" * OVER + b"\r\n0\r\n\r\n")
add("body", "Content-Length abc", get("/v1/info", headers="Content-Length: abc\r\n"))
add("body", "Content-Length -1", get("/v1/info", headers="Content-Length: -1\r\n"))
add("body", "two Content-Lengths", get("/v1/info", headers="Content-Length: 1\r\nContent-Length: 2\r\n") + b"ab")
add("body", "Content-Length and chunked", get("/v1/info", headers="Content-Length: 5\r\nTransfer-Encoding: chunked\r\n") + b"0\r\n\r\n")
add("body", "bad chunk size", get("/v1/info", headers="Transfer-Encoding: chunked\r\n") + b"zz\r\nab\r\n0\r\n\r\n")
add("body", "chunk without CRLF", get("/v1/info", headers="Transfer-Encoding: chunked\r\n") + b"2\r\nabXX0\r\n\r\n")
add("body", "Transfer-Encoding gzip", get("/v1/info", headers="Transfer-Encoding: gzip\r\n") + b"abc")
add("body", "body shorter than its length", get("/v1/info", headers="Content-Length: 50\r\n") + b"short")
add("body", "small body, then a request for a missing file",
    get("/v1/info", headers="Content-Length: 25\r\n") + b"GET /healthz HTTP/1.1\r\n\r\n" +
    get("/no-such-file"), before=[200])
# HTTP versions.
add("version", "HTTP/1.0, bad parameter", get("/v1/info?x=1", version="1.0"))
add("version", "HTTP/1.0 keep-alive, then a bad name", get("/v1/info", version="1.0", headers="Connection: keep-alive\r\n") + get("/v1/patch/99"), before=[200])
add("version", "HTTP/0.9", b"GET /v1/info\r\n\r\n")
add("version", "HTTP/2.0", get("/v1/info", version="2.0"))
add("version", "HTTP/1.x", get("/v1/info", version="1.x"))
add("version", "HTTP/11", get("/v1/info", version="11"))
add("version", "lower-case http", b"GET /v1/info http/1.1\r\n\r\n")
add("version", "HTTP/2 preface", b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n")
# Garbage between pipelined requests: the good ones before it are answered, then a 400, close.
for junk in [b"garbage\r\n\r\n", b"\x00\x01\x02\r\n\r\n", b"GET\r\n\r\n", b"HTTP/1.1 200 OK\r\n\r\n",
             b" GET / HTTP/1.1\r\n\r\n", b"GET / HTTP/1.1\r\nbad header\r\n\r\n",
b"GET / HTTP/1.1\r\nX\x00: 1\r\n\r\n",
             b"GET /v1/info HTTP/1.1\r\nHost: a\rb\r\n\r\n", b"\r\n\r\n\r\n\r\n\r\n\r\n"]:
    add("pipelined garbage", repr(junk[:24]), get("/healthz") + get("/v1/info") + junk +
        get("/healthz"), before=[200, 200])
# Truncated requests (the half-close ends them).
for cut in [b"G", b"GET", b"GET /v1/info", b"GET /v1/info HTTP/1.", b"GET /v1/info HTTP/1.1\r",
            b"GET /v1/info HTTP/1.1\r\nHost: x", b"GET /v1/info HTTP/1.1\r\nHost: x\r\n",
            b"GET /v1/info HTTP/1.1\r\nContent-Length: 10\r\n\r\nabc",
            b"GET /v1/info HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n5\r\nab"]:
    add("truncated", repr(cut[-20:]), cut)
add("truncated", "a good request, then half of one", get("/healthz") + b"GET /v1/in", before=[200])
# Odd targets.
for t in ["http://127.0.0.1/v1/info", "*", "v1/info", "//v1/info", "/v1//info", "/v1/info/",
          "/v1/patch/", "/v1/../v1/info", "/V1/INFO", "/v1/info#frag", "/v1/region?%zz=1",
          "/v1/info?a", "/%", "/a%2"]:
    add("target", t, get(t))
# Path traversal in static files (--web): every way out must be 400 or 404, never the secret.
for t in ["/../secret.txt", "/..%2fsecret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt",
          "/.%2e/secret.txt", "/%2e./secret.txt", "/js/../../secret.txt", "/js/%2e%2e/%2e%2e/secret.txt",
          "/..\\secret.txt", "/%5c..%5csecret.txt", "/link.txt", "/up/secret.txt", "/up/../secret.txt",
          "//etc/passwd", "/%2fetc%2fpasswd", "/etc/passwd%00.html", "/index.html%00", "/./index.html",
          "/%252e%252e/secret.txt", "/js/./app.js", "/js/app.js/..", "/.."]:
    add("traversal", t, get(t))

ok = True
counts = {}


def statuses_of(data):
    out = []
    for part in data.split(b"HTTP/1.")[1:]:
        head = part[:6].split(b" ")
        if len(head) > 1 and head[1][:3].isdigit():
            out.append(int(head[1][:3]))
    return out


def run(data):
    s = socket.create_connection(("127.0.0.1", PORT), timeout=5)
    got = b""
    t0 = time.monotonic()
    try:
        s.sendall(data)
        s.shutdown(socket.SHUT_WR)
        while True:
            b = s.recv(65536)
            if not b:
                break
            got += b
    except ConnectionResetError:
        pass  # closed with our bytes unread: a close
    except BrokenPipeError:
        pass
    except socket.timeout:
        return None, got
    finally:
        s.close()
    return time.monotonic() - t0, got


def healthy():
    took, got = run(get("/healthz"))
    return took is not None and statuses_of(got) == [200]


for category, what, data, before in cases:
    took, got = run(data)
    statuses = statuses_of(got)
    problem = None
    if took is None:
        problem = "no close within 5 s (a stall)"
    elif SECRET in got:
        problem = "served the secret outside the web folder"
    elif statuses[: len(before)] != before:
        problem = "expected %s before the bad part, got %s" % (before, statuses)
    elif any(s >= 500 for s in statuses):
        problem = "a 5xx: %s" % statuses
    elif len(statuses) > len(before) + 1:
        problem = "answers past the bad part: %s" % statuses
    elif len(statuses) == len(before) + 1 and not 400 <= statuses[-1] < 500:
        problem = "answered %d, not 4xx" % statuses[-1]
    if problem is None and not healthy():
        problem = "the server no longer answers /healthz"
    counts.setdefault(category, [0, 0])[0 if problem is None else 1] += 1
    if problem:
        ok = False
        print("FAIL [%s] %s: %s" % (category, what[:60], problem))
for category, (good, bad) in counts.items():
    print("%-18s %3d cases, %d failed" % (category, good + bad, bad))
print("malformed: %s: %d cases" % ("PASS" if ok else "FAIL", len(cases)))
sys.exit(0 if ok else 1)
