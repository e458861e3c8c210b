"""The MAVLink layer under one name, for callers outside it (commands, tools, tests): `link.Codec`, `link.RESULT_...`.

Why a door: the layer is split by job (constants.py, codec.py, parser.py, transport.py; protocol.py
for what the fleet announces), and modules inside it import those directly; a caller outside it
needs one import that does not change when the inside is rearranged.
"""

from __future__ import annotations

from aerosurv_fdm.mavlink.codec import Codec as Codec
from aerosurv_fdm.mavlink.codec import layout as layout
from aerosurv_fdm.mavlink.codec import with_fixed_crc as with_fixed_crc
from aerosurv_fdm.mavlink.codec import x25_crc as x25_crc
from aerosurv_fdm.mavlink.constants import *  # noqa: F403 - every MAVLink number, under the package's names
from aerosurv_fdm.mavlink.parser import Parser as Parser
from aerosurv_fdm.mavlink.parser import count as count
from aerosurv_fdm.mavlink.parser import frame_bytes as frame_bytes
from aerosurv_fdm.mavlink.parser import is_signed as is_signed
from aerosurv_fdm.mavlink.transport import LinkError as LinkError
from aerosurv_fdm.mavlink.transport import MemoryLink as MemoryLink
from aerosurv_fdm.mavlink.transport import Transport as Transport
from aerosurv_fdm.mavlink.transport import UdpLink as UdpLink
from aerosurv_fdm.mavlink.transport import memory_pair as memory_pair
from aerosurv_fdm.mavlink.transport import open_link as open_link
