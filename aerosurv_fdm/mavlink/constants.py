"""MAVLink's numbers under the names this package uses, and the dialect they come from.

Why one module: the dialect is imported here once, after MAVLINK20 is set (MAVLink 2 framing and
signing), and every other module of the package names MAVLink's numbers through it, so none needs
pymavlink's API. Mode names come from pymavlink's ArduPlane table, the one MAVProxy shows.
"""

from __future__ import annotations

import functools
import operator
import os

os.environ["MAVLINK20"] = "1"  # before the dialect import: MAVLink 2 framing and signing

from typing import Any  # noqa: E402

from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as dialect  # noqa: E402

Message = Any  # a `Decoded` or a pymavlink message object; typed loosely so no other module needs pymavlink


def _bits(prefix: str, names: str) -> int:
    """The OR of the dialect's flags `prefix + name`, names separated by spaces."""
    return functools.reduce(operator.or_, (getattr(dialect, prefix + n) for n in names.split()))


TYPE_FIXED_WING = dialect.MAV_TYPE_FIXED_WING
TYPE_GCS = dialect.MAV_TYPE_GCS
TYPE_ONBOARD_CONTROLLER = dialect.MAV_TYPE_ONBOARD_CONTROLLER
AUTOPILOT_ARDUPILOTMEGA = dialect.MAV_AUTOPILOT_ARDUPILOTMEGA
AUTOPILOT_INVALID = dialect.MAV_AUTOPILOT_INVALID
STATE_ACTIVE = dialect.MAV_STATE_ACTIVE
MODE_FLAG_CUSTOM = dialect.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
MODE_FLAG_ARMED = dialect.MAV_MODE_FLAG_SAFETY_ARMED
MODE_FLAG_STABILIZE = dialect.MAV_MODE_FLAG_STABILIZE_ENABLED
MODE_FLAG_GUIDED = dialect.MAV_MODE_FLAG_GUIDED_ENABLED
FRAME_GLOBAL = dialect.MAV_FRAME_GLOBAL
FRAME_GLOBAL_RELATIVE_ALT_INT = dialect.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
LANDED_STATE_IN_AIR = dialect.MAV_LANDED_STATE_IN_AIR
VTOL_STATE_UNDEFINED = dialect.MAV_VTOL_STATE_UNDEFINED

CMD_DO_SET_MODE = dialect.MAV_CMD_DO_SET_MODE
CMD_DO_REPOSITION = dialect.MAV_CMD_DO_REPOSITION
CMD_GUIDED_CHANGE_HEADING = dialect.MAV_CMD_GUIDED_CHANGE_HEADING
CMD_REQUEST_MESSAGE = dialect.MAV_CMD_REQUEST_MESSAGE
CMD_GET_HOME_POSITION = dialect.MAV_CMD_GET_HOME_POSITION
CMD_REQUEST_AUTOPILOT_CAPABILITIES = dialect.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES
REPOSITION_FLAG_CHANGE_MODE = dialect.MAV_DO_REPOSITION_FLAGS_CHANGE_MODE

RESULT_ACCEPTED = dialect.MAV_RESULT_ACCEPTED
RESULT_DENIED = dialect.MAV_RESULT_DENIED
RESULT_UNSUPPORTED = dialect.MAV_RESULT_UNSUPPORTED
RESULT_FAILED = dialect.MAV_RESULT_FAILED
RESULT_TEMPORARILY_REJECTED = dialect.MAV_RESULT_TEMPORARILY_REJECTED

MSG_ID_SET_MODE = dialect.MAVLINK_MSG_ID_SET_MODE
MSG_ID_AUTOPILOT_VERSION = dialect.MAVLINK_MSG_ID_AUTOPILOT_VERSION
CMD_NAV_WAYPOINT = dialect.MAV_CMD_NAV_WAYPOINT
CMD_NAV_LOITER_UNLIM = dialect.MAV_CMD_NAV_LOITER_UNLIM
CMD_NAV_RETURN_TO_LAUNCH = dialect.MAV_CMD_NAV_RETURN_TO_LAUNCH
CMD_NAV_FENCE_CIRCLE_INCLUSION = dialect.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION
CMD_NAV_RALLY_POINT = dialect.MAV_CMD_NAV_RALLY_POINT
CMD_MISSION_START = dialect.MAV_CMD_MISSION_START
CMD_COMPONENT_ARM_DISARM = dialect.MAV_CMD_COMPONENT_ARM_DISARM
CMD_DO_CHANGE_SPEED = dialect.MAV_CMD_DO_CHANGE_SPEED
CMD_DO_SET_HOME = dialect.MAV_CMD_DO_SET_HOME
CMD_SET_MESSAGE_INTERVAL = dialect.MAV_CMD_SET_MESSAGE_INTERVAL
CMD_GET_MESSAGE_INTERVAL = dialect.MAV_CMD_GET_MESSAGE_INTERVAL

MISSION_TYPE_MISSION = dialect.MAV_MISSION_TYPE_MISSION
MISSION_TYPE_FENCE = dialect.MAV_MISSION_TYPE_FENCE
MISSION_TYPE_RALLY = dialect.MAV_MISSION_TYPE_RALLY
MISSION_ACCEPTED = dialect.MAV_MISSION_ACCEPTED
MISSION_DENIED = dialect.MAV_MISSION_DENIED
MISSION_UNSUPPORTED = dialect.MAV_MISSION_UNSUPPORTED
MISSION_INVALID_SEQUENCE = dialect.MAV_MISSION_INVALID_SEQUENCE
MISSION_INVALID = dialect.MAV_MISSION_INVALID

SEVERITY_WARNING = dialect.MAV_SEVERITY_WARNING
SEVERITY_INFO = dialect.MAV_SEVERITY_INFO

# what the vehicles really do (AUTOPILOT_VERSION); no FTP, no offboard position targets
CAPABILITIES = _bits(
    "MAV_PROTOCOL_CAPABILITY_",
    "MAVLINK2 COMMAND_INT MISSION_INT MISSION_FLOAT MISSION_FENCE MISSION_RALLY PARAM_FLOAT PARAM_ENCODE_C_CAST",
)
SENSORS_PRESENT = _bits(
    "MAV_SYS_STATUS_",
    "SENSOR_3D_GYRO SENSOR_3D_ACCEL SENSOR_ABSOLUTE_PRESSURE SENSOR_DIFFERENTIAL_PRESSURE SENSOR_GPS"
    " SENSOR_ANGULAR_RATE_CONTROL SENSOR_ATTITUDE_STABILIZATION SENSOR_YAW_POSITION SENSOR_XY_POSITION_CONTROL"
    " SENSOR_MOTOR_OUTPUTS AHRS GEOFENCE PREARM_CHECK",
)
ADSB_ALTITUDE_GEOMETRIC = dialect.ADSB_ALTITUDE_TYPE_GEOMETRIC
ADSB_EMITTER_UAV = dialect.ADSB_EMITTER_TYPE_UAV
ADSB_FLAGS = _bits("ADSB_FLAGS_", "VALID_COORDS VALID_ALTITUDE VALID_HEADING VALID_VELOCITY VALID_CALLSIGN SIMULATED")
GPS_FIX_3D = dialect.GPS_FIX_TYPE_3D_FIX
PARAM_TYPE_REAL32 = dialect.MAV_PARAM_TYPE_REAL32
PARAM_TYPE_INT16 = dialect.MAV_PARAM_TYPE_INT16

SIGNED_FLAG = dialect.MAVLINK_IFLAG_SIGNED
UNSIGNED_OK = frozenset({"HEARTBEAT", "RADIO_STATUS"})  # harmless ids accepted without a signature

PLANE_MODE_NAMES: dict[int, str] = dict(mavutil.mode_mapping_apm)  # ArduPlane's custom_mode -> name, as MAVProxy


def message_id(name: str) -> int:
    """MAVLink id of a message name ('HEARTBEAT' -> 0)."""
    return getattr(dialect, f"MAVLINK_MSG_ID_{name}")


def message_name(msgid: int) -> str | None:
    """Name of a message id ('HEARTBEAT'), None if the dialect has no such message."""
    cls = dialect.mavlink_map.get(msgid)
    return cls.msgname if cls is not None else None


def command_name(command: int) -> str:
    """'MAV_CMD_...' name of a command id, or its number."""
    entry = dialect.enums["MAV_CMD"].get(command)
    return entry.name if entry else str(command)


# what link.py re-exports: the numbers, the name lookups and the message type (not this module's imports)
__all__ = [n for n in dict(globals()) if n.isupper() or n in ("Message", "message_id", "message_name", "command_name")]
