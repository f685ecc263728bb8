#!/usr/bin/env python3
"""The layer check (docs/design.md, "Layers"): reads every `#include` of the project's C++ files
and fails on an include that goes against the arrows or around a circle.

    python3 scripts/check-layers.py [ROOT]     (ROOT: the repository, by default this one)

The arrows: server -> service -> store -> core; web-client/wasm -> core; ingest -> core. A layer
includes its own headers and those of the layers its arrows reach (the server reaches core's
value types through the service, never the store itself). The codec also stays clear of every
file, socket, compression and format library, so that all of it compiles to WebAssembly.
Tools (cli, tests, bench, fuzz, experiments) may include anything but the server's private
sources. Exit status 0 when every rule holds, 1 with one line per finding otherwise.
"""

import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')

# Folder -> the project layers (include prefixes spherelet/<name>/) it may include.
OWN = {
    "core": {"core"},
    "store": {"core", "store"},
    "service": {"core", "store", "service"},
    "server": {"core", "service", "server", "v1"},
    "ingest": {"core", "ingest"},
    "web-client/wasm": {"core"},
    "experiments": {"core", "ingest", "experiments"},
}
PROJECT_LAYERS = {"core", "store", "service", "server", "ingest", "experiments", "v1"}

# System headers the codec must never see: files, sockets, compression, formats, networking.
CODEC_FORBIDDEN = re.compile(
    r"^(boost/|zlib\.h|zstd\.h|png\.h|gdal|cpl_|ogr_|google/protobuf|nlohmann/|spdlog/|"
    r"fcntl\.h|unistd\.h|dirent\.h|sys/(stat|file|socket|types|uio)\.h|netinet/|arpa/|netdb\.h|"
    r"fstream|filesystem|cstdio|stdio\.h)")
# Outside the codec, only the server and the tools may use networking.
NETWORK = re.compile(r"^(boost/(asio|beast)|sys/socket\.h|netinet/|arpa/|netdb\.h)")

SOURCE_DIRS = ["core", "store", "service", "server", "ingest", "experiments", "web-client/wasm",
               "cli", "tests", "bench", "fuzz"]
EXTENSIONS = (".h", ".hpp", ".cpp", ".cc")


# Native tools that live beside a layer's sources without being part of it.
TOOLS = {"web-client/wasm/client_tool.cpp"}


def layer_of(rel):
    if rel in TOOLS:
        return None
    for folder in sorted(OWN, key=len, reverse=True):
        if rel == folder or rel.startswith(folder + "/"):
            return folder
    return None  # a tool


def project_files(root):
    for top in SOURCE_DIRS:
        base = os.path.join(root, top)
        for folder, dirs, files in os.walk(base):
            dirs[:] = [d for d in dirs if d not in ("node_modules", "corpus")]
            for name in files:
                if name.endswith(EXTENSIONS):
                    path = os.path.join(folder, name)
                    yield os.path.relpath(path, root).replace(os.sep, "/")


def header_index(root, files):
    """spherelet/<layer>/<name>.h -> the file that defines it."""
    index = {}
    for rel in files:
        m = re.search(r"/include/(spherelet/.+)$", rel)
        if m:
            index[m.group(1)] = rel
    return index


def resolve(root, rel, target, index):
    if target in index:
        return index[target]
    local = os.path.normpath(os.path.join(os.path.dirname(rel), target)).replace(os.sep, "/")
    if os.path.isfile(os.path.join(root, local)):
        return local
    return None


def check(root):
    files = sorted(project_files(root))
    index = header_index(root, files)
    findings = []
    graph = {rel: [] for rel in files}
    for rel in files:
        layer = layer_of(rel)
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
            lines = f.readlines()
        for number, line in enumerate(lines, 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            quoted, target = m.group(1) == '"', m.group(2)
            where = f"{rel}:{number}"
            if quoted:
                found = resolve(root, rel, target, index)
                if found:
                    graph[rel].append(found)
                # server/src is the server's own: only the server and the fuzz target that
                # drives its session's steps read it.
                if found and found.startswith("server/src/") and layer != "server" \
                        and not rel.startswith("fuzz/"):
                    findings.append(f"{where}: {rel} includes the server's private {found}")
            project = re.match(r"^spherelet/([^/]+)/", target)
            if project and project.group(1) in PROJECT_LAYERS and layer is not None:
                if project.group(1) not in OWN[layer]:
                    findings.append(f"{where}: {layer} may not include {target} "
                                    f"(allowed: {', '.join(sorted(OWN[layer]))})")
            if layer in ("core", "web-client/wasm") and not quoted and CODEC_FORBIDDEN.match(target):
                findings.append(f"{where}: the codec may not include <{target}> "
                                "(no file, socket, compression or format in core)")
            if layer in ("store", "service", "ingest") and not quoted and NETWORK.match(target):
                findings.append(f"{where}: {layer} may not include <{target}> (no networking)")
    findings += circles(graph)
    return findings


def circles(graph):
    """Every strongly connected component of more than one file, or a file including itself."""
    order, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        # Iterative Tarjan: the include graph is deep enough to matter for recursion limits.
        work = [(v, iter(graph[v]))]
        order[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        while work:
            node, edges = work[-1]
            advanced = False
            for w in edges:
                if w not in graph:
                    continue
                if w not in order:
                    order[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(graph[w])))
                    advanced = True
                    break
                if w in on_stack:
                    low[node] = min(low[node], order[w])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == order[node]:
                component = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.append(w)
                    if w == node:
                        break
                if len(component) > 1 or node in graph[node]:
                    out.append("a circle of includes: " + " -> ".join(sorted(component)))

    for v in graph:
        if v not in order:
            visit(v)
    return out


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                           os.path.join(os.path.dirname(__file__), ".."))
    findings = check(root)
    for f in findings:
        print(f)
    if findings:
        print(f"check-layers: {len(findings)} finding(s) in {root}")
        return 1
    print(f"check-layers: every include of {root} follows the layers, no circle")
    return 0


if __name__ == "__main__":
    sys.exit(main())
