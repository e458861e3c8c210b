# Scenario preset 'storm': the flight-cond2 mission (missions/flight-cond2.yaml: condition 2, simultaneous
# detection, arc turns, the calibrated PSw/EV learning rate; its fields are copied here, a mission file has no
# inheritance) plus the operating conditions at the end of this file, the only difference. docs/scenarios.md has the
# meaning of every knob, the measured success of each policy here and the command that measures it.
# Models: a gale, 25 m/s (about 50 kt, Beaufort 10), from a random direction with severe turbulence
# (MIL-F-8785C / MIL-HDBK-1797 severe level): a wind of 30 % of the searchers' airspeed, near the limit a
# 300 km/h aircraft can still hold a ground track against.
schema_version: 1
name: storm
seed: 1
searchers:
  turn: arc
detection:
  rule: simultaneous
learner:
  eta: 207956.3
state:
  condition: 2
training:
  episodes: 20000
weather:
  wind_speed_ms: 25.0
  wind_from: random
  turbulence: severe
