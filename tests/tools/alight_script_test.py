"""`./alight COMMAND --help` prints that command's help and neither installs nor builds
anything: every tool the script would run (cmake, ctest, apt-get, sudo, dpkg-query, npm) is a stub
that notes its call and fails. Without --help the same stubs are reached, so the check can
fail."""

import os
import stat
import subprocess
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOLS = ("cmake", "ctest", "apt-get", "sudo", "dpkg-query", "npm")


class Help(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.calls = os.path.join(self.tmp.name, "calls")
        for tool in TOOLS:
            path = os.path.join(self.tmp.name, tool)
            with open(path, "w") as f:
                f.write(f"#!/bin/sh\necho {tool} >> '{self.calls}'\nexit 1\n")
            os.chmod(path, stat.S_IRWXU)
        self.env = dict(os.environ, PATH=self.tmp.name + os.pathsep + os.environ["PATH"])

    def tearDown(self):
        self.tmp.cleanup()

    def run_alight(self, *args):
        return subprocess.run([os.path.join(ROOT, "alight"), *args], env=self.env, capture_output=True, text=True,
                              timeout=60)

    def called(self):
        if not os.path.exists(self.calls):
            return []
        with open(self.calls) as f:
            return f.read().split()

    def test_each_command_prints_its_help_without_installing_or_building(self):
        for command in ("test", "build", "cross", "deps", "bench", "fuzz", "package"):
            for flag in ("--help", "-h"):
                with self.subTest(command=command, flag=flag):
                    r = self.run_alight(command, flag)
                    self.assertEqual(r.returncode, 0, r.stderr)
                    self.assertTrue(r.stdout.startswith(f"usage: ./alight {command}"), r.stdout)
                    self.assertNotIn("[alight]", r.stdout + r.stderr)
                    self.assertEqual(self.called(), [])

    def test_without_help_the_stubs_are_reached(self):
        r = self.run_alight("deps")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("dpkg-query", self.called())


if __name__ == "__main__":
    unittest.main()
