"""MAVLink: vehicle endpoints, the fleet, the pilot client, signing and tlogs (pymavlink only via `constants.py`)."""
