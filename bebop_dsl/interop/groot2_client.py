"""A minimal Groot2 monitor client: asks a BT.CPP Groot2Publisher what Groot2 would ask.

The publisher is a ZMQ REP socket on localhost:PORT. A request is one 6-byte frame
(protocol id 2, a request type byte, a 4-byte request id, little-endian); the reply is a
22-byte header (the request's 6 bytes and a 16-byte tree id) and a payload: for 'T' the tree
as XML, for 'S' three bytes per node (uid as uint16, status as uint8; a node back to IDLE is
reported as 10 + the status it had). This client speaks ZMTP 3.0 (the ZMQ wire protocol, NULL
security) over a plain TCP socket as a REQ peer, so no ZMQ library is needed.

bebop uses it to know that a publisher is serving (see `GrootSession`), and the tests use it
to check what Groot2 would display.
"""
from __future__ import annotations

import socket
import struct
import time

PROTOCOL_ID = 2
FULLTREE, STATUS = "T", "S"
IDLE, RUNNING, SUCCESS, FAILURE, SKIPPED = 0, 1, 2, 3, 4


class Groot2Client:
    """A REQ connection to a Groot2Publisher. `request(kind)` returns (header, payload)."""

    def __init__(self, port: int, host: str = "127.0.0.1", timeout: float = 5.0):
        self.sock = socket.create_connection((host, port), timeout=timeout)
        self._request_id = 0
        try:
            # greeting: signature, version 3.0, mechanism NULL, as-server 0, filler
            self.sock.sendall(b"\xff" + b"\x00" * 8 + b"\x7f" + b"\x03\x00" + b"NULL".ljust(20, b"\x00") + b"\x00" * 32)
            greeting = self._recv(64)
            if greeting[0] != 0xFF or greeting[9] != 0x7F or greeting[10] < 3:
                raise ConnectionError("the peer does not speak ZMTP 3")
            self._send(b"\x05READY\x0bSocket-Type" + struct.pack(">I", 3) + b"REQ", command=True)
            flags, body = self._read_frame()
            if not flags & 4 or body[1:6] != b"READY":
                raise ConnectionError("no ZMTP READY from the peer")
        except BaseException:
            self.sock.close()
            raise

    def _recv(self, n: int) -> bytes:
        data = b""
        while len(data) < n:
            chunk = self.sock.recv(n - len(data))
            if not chunk:
                raise ConnectionError("the publisher closed the connection")
            data += chunk
        return data

    def _send(self, body: bytes, more: bool = False, command: bool = False) -> None:
        flags = (1 if more else 0) | (4 if command else 0)
        if len(body) > 255:
            self.sock.sendall(bytes([flags | 2]) + struct.pack(">Q", len(body)) + body)
        else:
            self.sock.sendall(bytes([flags, len(body)]) + body)

    def _read_frame(self) -> tuple[int, bytes]:
        flags = self._recv(1)[0]
        size = struct.unpack(">Q", self._recv(8))[0] if flags & 2 else self._recv(1)[0]
        return flags, self._recv(size)

    def request(self, kind: str) -> tuple[bytes, bytes]:
        self._request_id += 1
        header = struct.pack("<BBI", PROTOCOL_ID, ord(kind), self._request_id)
        self._send(b"", more=True)  # the REQ envelope's empty delimiter
        self._send(header)
        parts = []
        while True:
            flags, body = self._read_frame()
            parts.append(body)
            if not flags & 1:
                break
        if len(parts) < 3 or parts[0] != b"" or parts[1][:6] != header:
            raise ConnectionError(f"unexpected reply to {kind!r}: {[p[:32] for p in parts]}")
        return parts[1], parts[2]

    def tree_xml(self) -> str:
        return self.request(FULLTREE)[1].decode()

    def statuses(self) -> dict[int, int]:
        """node uid -> its status now, or the last one it had if it is back to IDLE."""
        payload = self.request(STATUS)[1]
        out = {}
        for k in range(0, len(payload) - 2, 3):
            uid, status = struct.unpack("<HB", payload[k:k + 3])
            out[uid] = status - 10 if status >= 10 else status
        return out

    def close(self) -> None:
        self.sock.close()

    def __enter__(self) -> "Groot2Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def wait_until_serving(port: int, timeout: float = 5.0) -> None:
    """Return once the publisher on `port` has answered a request (raises TimeoutError)."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            with Groot2Client(port, timeout=max(0.1, deadline - time.monotonic())) as client:
                client.request(FULLTREE)
            return
        except OSError as exc:
            if time.monotonic() > deadline:
                raise TimeoutError(f"no Groot2Publisher answered on port {port}: {exc}") from None
            time.sleep(0.02)
