"""Helpers shared by the report tests (test_mc_report.py, test_latency_report.py)."""
import struct


def is_png(path):
    """True when path is a PNG wider than 100 px."""
    with open(path, "rb") as f:
        head = f.read(24)
    return head[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", head[16:24])[0] > 100
