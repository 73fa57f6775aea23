#!/usr/bin/env python3
"""toolchain/deploy-ardrone2 against a fake drone: a telnet server that negotiates options as
BusyBox's telnetd does, echoes each line and answers its status echo (nothing is run: the
commands kill processes); and the errors a user meets (drone unreachable, name instead of
address, binary missing)."""
import os
import re
import socket
import subprocess
import sys
import tempfile
import threading

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEPLOY = os.path.join(ROOT, "toolchain", "deploy-ardrone2")
IAC, DO, WILL = 255, 253, 251


def fake_telnetd(server, log):
    conn, _ = server.accept()
    with conn:
        conn.sendall(bytes([IAC, DO, 24, IAC, WILL, 1]) + b"\r\nBusyBox v1.14.0 built-in shell (ash)\r\n# ")
        buf = b""
        while True:
            data = conn.recv(4096)
            if not data:
                return
            data = data.replace(bytes([IAC, 252, 24]), b"").replace(bytes([IAC, 254, 1]), b"")
            buf += data
            while b"\n" in buf:
                line, _, buf = buf.partition(b"\n")
                log.append(line.decode())
                m = re.search(rb"echo __ali''ght_(\d+)__\$\?", line)
                out = b"__alight_" + m.group(1) + b"__0\n" if m else b""
                conn.sendall(line + b"\r\n" + out.replace(b"\n", b"\r\n") + b"# ")


def main():
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    log = []
    t = threading.Thread(target=fake_telnetd, args=(server, log), daemon=True)
    t.start()
    r = subprocess.run([sys.executable, DEPLOY, "--drone", "127.0.0.1", "--telnet-port", str(server.getsockname()[1]),
                        "--restore", "--timeout", "5"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    assert "Parrot's firmware restarted" in r.stdout, r.stdout
    assert any("killall drone_app" in l for l in log), log
    assert any("program.elf.respawner.sh" in l for l in log), log

    closed = socket.socket()
    closed.bind(("127.0.0.1", 0))
    port = closed.getsockname()[1]
    closed.close()
    r = subprocess.run([sys.executable, DEPLOY, "--drone", "127.0.0.1", "--telnet-port", str(port), "--stop",
                        "--timeout", "2"], capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and "cannot reach the drone's telnet at 127.0.0.1" in r.stderr, r.stderr

    r = subprocess.run([sys.executable, DEPLOY, "--ground", "lab-pc", "--mocap", "10.0.0.3:3883"],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and "numeric IPv4 address" in r.stderr, r.stderr

    with tempfile.TemporaryDirectory() as tmp:
        r = subprocess.run([sys.executable, DEPLOY, "--ground", "10.0.0.2", "--mocap", "10.0.0.3:3883", "--binary",
                            os.path.join(tmp, "drone_app")], capture_output=True, text=True, timeout=30)
        assert r.returncode != 0 and "is missing (build it with ./alight cross)" in r.stderr, r.stderr
    print("deploy-ardrone2: restore over a fake telnetd, and its three user errors: ok")


if __name__ == "__main__":
    main()
