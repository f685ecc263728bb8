#!/usr/bin/env python3
"""Tests of scripts/check-layers.py: it passes on small trees that follow the layers and fails,
naming the include, on each kind of violation planted in a copy of such a tree.

    python3 tests/layers/check_layers_test.py
"""

import os
import subprocess
import sys
import tempfile
import unittest

CHECK = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "check-layers.py")

# A tree that follows the arrows: server -> service -> store -> core.
GOOD = {
    "core/include/spherelet/core/a.h": '#pragma once\n#include <vector>\n',
    "core/include/spherelet/core/b.h": '#pragma once\n#include "spherelet/core/a.h"\n',
    "core/src/b.cpp": '#include "spherelet/core/b.h"\n#include <thread>\n',
    "store/include/spherelet/store/s.h": '#pragma once\n#include "spherelet/core/b.h"\n',
    "store/src/s.cpp": '#include "spherelet/store/s.h"\n#include <zlib.h>\n#include <fcntl.h>\n',
    "service/include/spherelet/service/v.h": '#pragma once\n#include "spherelet/store/s.h"\n',
    "server/src/x.cpp": '#include "spherelet/service/v.h"\n#include <boost/asio.hpp>\n',
    "tests/core/b_test.cpp": '#include "spherelet/core/b.h"\n#include "spherelet/store/s.h"\n',
}


def run_check(files):
    with tempfile.TemporaryDirectory() as root:
        for rel, text in files.items():
            path = os.path.join(root, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w") as f:
                f.write(text)
        p = subprocess.run([sys.executable, CHECK, root], capture_output=True, text=True)
        return p.returncode, p.stdout


def with_change(rel, text):
    files = dict(GOOD)
    files[rel] = text
    return files


class CheckLayers(unittest.TestCase):
    def assert_fails(self, files, *words):
        code, out = run_check(files)
        self.assertEqual(code, 1, out)
        for w in words:
            self.assertIn(w, out)

    def test_a_tree_that_follows_the_layers_passes(self):
        code, out = run_check(GOOD)
        self.assertEqual(code, 0, out)

    def test_the_repository_itself_passes(self):
        p = subprocess.run([sys.executable, CHECK], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout)

    def test_a_circle_of_two_headers_fails(self):
        self.assert_fails(
            with_change("core/include/spherelet/core/a.h",
                        '#pragma once\n#include "spherelet/core/b.h"\n'),
            "a circle of includes", "core/include/spherelet/core/a.h",
            "core/include/spherelet/core/b.h")

    def test_a_circle_through_a_source_and_layers_fails(self):
        # store's header includes a core header that includes it back: both a circle and a
        # wrong arrow.
        files = with_change("core/include/spherelet/core/a.h",
                            '#pragma once\n#include "spherelet/store/s.h"\n')
        self.assert_fails(files, "a circle of includes", "core may not include spherelet/store/s.h")

    def test_core_including_zlib_fails(self):
        self.assert_fails(with_change("core/src/b.cpp", '#include <zlib.h>\n'),
                          "core/src/b.cpp:1", "<zlib.h>")

    def test_core_including_a_posix_file_or_socket_header_fails(self):
        for header in ("fcntl.h", "unistd.h", "sys/socket.h", "sys/stat.h", "fstream"):
            with self.subTest(header=header):
                self.assert_fails(with_change("core/src/b.cpp", f"#include <{header}>\n"),
                                  f"<{header}>")

    def test_core_including_boost_fails(self):
        self.assert_fails(with_change("core/src/b.cpp", '#include <boost/asio.hpp>\n'),
                          "<boost/asio.hpp>")

    def test_store_including_the_service_fails(self):
        self.assert_fails(
            with_change("store/src/s.cpp", '#include "spherelet/service/v.h"\n'),
            "store may not include spherelet/service/v.h")

    def test_anything_below_the_server_including_the_server_fails(self):
        for rel in ("core/src/b.cpp", "store/src/s.cpp"):
            with self.subTest(file=rel):
                self.assert_fails(with_change(rel, '#include "spherelet/server/wire.h"\n'),
                                  "may not include spherelet/server/wire.h")

    def test_the_service_including_networking_fails(self):
        self.assert_fails(
            with_change("service/include/spherelet/service/v.h",
                        '#pragma once\n#include <boost/beast.hpp>\n'),
            "service may not include <boost/beast.hpp>")


if __name__ == "__main__":
    unittest.main()
