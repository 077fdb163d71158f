#!/usr/bin/env python3
"""Secured runs (run_scenario.sh --secure) over real DDS.

Usage: security.py TEST (see TESTS below). The wire test captures loopback UDP with a raw
socket and needs root; without it, it reports itself skipped (exit 77).
"""
import csv
import os
import pathlib
import socket
import struct
import subprocess
import sys
import threading

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests/integration"))
from integration import FIVE, check, check_lockstep_sequence, check_same_results, fail, run, scratch  # noqa: E402

SKIP = 77


class LoopbackCapture:
    """Every UDP payload sent on lo to the ports of one DDS domain, while active."""

    def __init__(self, domain):
        self.lo, self.hi = 7400 + 250 * domain, 7400 + 250 * domain + 250
        self.payloads = []
        self.sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
        self.sock.bind(("lo", 0))
        self.sock.settimeout(0.2)
        self.running = True
        self.thread = threading.Thread(target=self._loop, daemon=True)
        self.thread.start()

    def _loop(self):
        while self.running:
            try:
                frame, addr = self.sock.recvfrom(65535)
            except socket.timeout:
                continue
            if addr[2] == socket.PACKET_OUTGOING:
                continue  # lo shows each frame twice; keep the incoming copy
            if len(frame) < 14 + 20 + 8 or frame[12:14] != b"\x08\x00" or frame[14 + 9] != 17:
                continue
            ihl = (frame[14] & 0x0F) * 4
            udp = 14 + ihl
            dport = struct.unpack("!H", frame[udp + 2:udp + 4])[0]
            if self.lo <= dport < self.hi:
                self.payloads.append(frame[udp + 8:])

    def stop(self):
        self.running = False
        self.thread.join()
        self.sock.close()
        return self.payloads


def recorded_pairs(run_dir):
    """Consecutive intervals' values of each recorded range (lower and upper), to 6 decimals
    as in FlexibilityRange.csv: a range's sample carries them as adjacent doubles."""
    seqs = {}
    with open(run_dir / "FlexibilityRange.csv", newline="") as f:
        for r in csv.DictReader(f):
            for k in ("lower_kw", "upper_kw"):
                seqs.setdefault((r["step"], r["house_id"], k), []).append((int(r["interval"]), float(r[k])))
    pairs = set()
    for seq in seqs.values():
        vals = [v for _, v in sorted(seq)]
        pairs.update((round(a, 6), round(b, 6)) for a, b in zip(vals, vals[1:]) if a != b)
    return pairs


def plaintext_hits(payloads, pairs, needle=b"BESS1"):
    """Recorded range pairs found as adjacent little-endian doubles, and the needle's count."""
    hits = set()
    strings = 0
    for p in payloads:
        strings += p.count(needle)
        for i in range(0, len(p) - 15):
            x, y = struct.unpack_from("<dd", p, i)
            if not (abs(x) < 1e4 and abs(y) < 1e4):
                continue
            key = (round(x, 6), round(y, 6))
            if key in pairs:
                hits.add(key)
    return len(hits), strings


def secured_and_plain(domain_plain, domain_secure):
    if os.geteuid() != 0:
        print("SKIP: capturing loopback traffic needs root (a raw socket)")
        sys.exit(SKIP)
    cap = LoopbackCapture(domain_plain)
    plain = run(FIVE, domain_plain)
    plain_payloads = cap.stop()
    cap = LoopbackCapture(domain_secure)
    # Groups of 2 houses: the hubs carry the five houses' topics on three participants each.
    os.environ["GEI_DDS_HOUSES_PER_GROUP"] = "2"
    try:
        secure = run(FIVE, domain_secure, "--secure")
    finally:
        del os.environ["GEI_DDS_HOUSES_PER_GROUP"]
    secure_payloads = cap.stop()
    return plain, plain_payloads, secure, secure_payloads


def test_wire_and_results():
    """--secure: the same files as a plain run; its datagrams carry no range value in clear."""
    plain, plain_payloads, secure, secure_payloads = secured_and_plain(61, 62)
    check_lockstep_sequence(secure)
    for hub in ("grid_sim", "utility"):
        log = (secure / f"logs/{hub}.log").read_text()
        check(f"DDS Security as '{hub}'; the houses' topics on 3 participant(s)" in log,
              f"{hub} did not carry the houses' topics on 3 secured participants (groups of 2)")
    files = check_same_results(plain, secure)
    values = recorded_pairs(plain)
    check(len(values) > 20, f"only {len(values)} range value pairs recorded")
    # The control: a plain run's datagrams do carry the values and the GFM names in clear.
    p_hits, p_strings = plaintext_hits(plain_payloads, values)
    check(p_hits > len(values) // 2 and p_strings > 0,
          f"plain run: {p_hits} of {len(values)} range value pairs and {p_strings} 'BESS1' found in {len(plain_payloads)} datagrams")
    s_hits, s_strings = plaintext_hits(secure_payloads, values)
    check(len(secure_payloads) > 100, f"only {len(secure_payloads)} secured datagrams captured")
    check(s_hits == 0 and s_strings == 0,
          f"secured run: {s_hits} range value pairs and {s_strings} 'BESS1' in clear in {len(secure_payloads)} datagrams")
    print(f"PASS secured run: {len(files)} files as the plain run; {len(secure_payloads)} datagrams, no range value in clear "
          f"(plain: {p_hits} of {len(values)} value pairs in clear)")


def test_bad_security_dir():
    """A security folder without a participant's files: a clear error, exit 2 from the launcher."""
    d = scratch("gei_sec_")
    r = subprocess.run([str(ROOT / "launch_scripts/make_security.sh"), str(FIVE)], capture_output=True, text=True)
    check(r.returncode == 2, f"make_security.sh without DIR: exit {r.returncode}")
    r = subprocess.run([str(ROOT / "launch_scripts/make_security.sh"), str(d / "nope.yaml"), str(d)], capture_output=True, text=True)
    check(r.returncode == 2 and "not found" in r.stderr, f"missing scenario: {r.returncode} {r.stderr!r}")
    # Fixed unicast ports inside the ephemeral range are refused before anything starts.
    lo, hi = (int(x) for x in pathlib.Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split())
    domain = (lo - 7400) // 250 + 1
    if 7400 + 250 * domain + 10 <= hi and domain <= 232:
        out = scratch("gei_run_")
        r = subprocess.run([str(ROOT / "launch_scripts/run_scenario.sh"), str(FIVE), "--out", str(out), "--secure",
                            "--domain", str(domain)], capture_output=True, text=True, timeout=120)
        check(r.returncode == 2 and "inside this machine's ephemeral port range" in r.stderr,
              f"--secure on domain {domain}: exit {r.returncode}, {r.stderr!r}")
        check(not (out / "logs/grid_sim.log").exists(), "a process started all the same")
    print("PASS bad security input")


TESTS = {f.__name__[5:]: f for f in (test_wire_and_results, test_bad_security_dir)}

if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in TESTS:
        fail(f"usage: security.py {{{'|'.join(TESTS)}}}")
    TESTS[sys.argv[1]]()
