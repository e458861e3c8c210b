"""MAVLink FTP: every request answered at once with a NAK, so a ground station falls back without waiting.

Why: MAVProxy and QGroundControl try FTP first (parameter and mission files); an unanswered request
costs about 6 s of "FTP: request timed out" per selected vehicle. The vehicles have no file system,
so every opcode gets NAK "unknown command"; AUTOPILOT_VERSION does not claim the FTP capability.
"""

from __future__ import annotations

import struct

from aerosurv_fdm.mavlink.codec import Codec
from aerosurv_fdm.mavlink.constants import Message

_HEADER = struct.Struct("<HBBBBBBI")  # seq, session, opcode, size, req_opcode, burst_complete, padding, offset
OP_NAK = 129
ERR_UNKNOWN_COMMAND = 7
PAYLOAD_LEN = 251


def nak(codec: Codec, msg: Message) -> bytes:
    """The NAK for one FILE_TRANSFER_PROTOCOL request (seq + 1, same session, the request's opcode)."""
    request = bytes(msg.payload[:12]).ljust(12, b"\0")
    seq, session, opcode = _HEADER.unpack(request)[:3]
    reply = _HEADER.pack((seq + 1) & 0xFFFF, session, OP_NAK, 1, opcode, 0, 0, 0) + bytes((ERR_UNKNOWN_COMMAND,))
    return codec.encode(
        "FILE_TRANSFER_PROTOCOL",
        target_network=0,
        target_system=msg.get_srcSystem(),
        target_component=msg.get_srcComponent(),
        payload=list(reply.ljust(PAYLOAD_LEN, b"\0")),
    )
