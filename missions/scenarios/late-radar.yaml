# Scenario preset 'late-radar': the flight-cond2 mission (missions/flight-cond2.yaml: condition 2, simultaneous
# detection, arc turns, the calibrated PSw/EV learning rate; its fields are copied here, a mission file has no
# inheritance) plus the operating conditions at the end of this file, the only difference. docs/scenarios.md has the
# meaning of every knob, the measured success of each policy here and the command that measures it.
# Models: a slow, late picture: the sentinel scans every other decision step (every 0.2 h, a track shared
# over a slow data link) and the searchers get it 2 steps (0.2 h, 90 km of UFV flight) after the scan.
schema_version: 1
name: late-radar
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
sensing:
  radar_period_steps: 2
  radar_latency_steps: 2
