# Scenario preset 'windy': the flight-cond2 mission (missions/flight-cond2.yaml: condition 2, simultaneous
# detection, arc turns, the calibrated PSw/EV learning rate; its fields are copied here, a mission file has no
# inheritance) plus the operating conditions at the end of this file, the only difference. docs/scenarios.md has the
# meaning of every knob, the measured success of each policy here and the command that measures it.
# Models: a steady strong breeze, 15 m/s (about 30 kt, Beaufort 7), from a new direction each episode. At
# 300 km/h airspeed it changes the ground speed by up to 18 % and carries every turn downwind.
schema_version: 1
name: windy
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
  wind_speed_ms: 15.0
  wind_from: random
