# Scenario preset 'attrition': the flight-cond2 mission (missions/flight-cond2.yaml: condition 2, simultaneous
# detection, arc turns, the calibrated PSw/EV learning rate; its fields are copied here, a mission file has no
# inheritance) plus the operating conditions at the end of this file, the only difference. docs/scenarios.md has the
# meaning of every knob, the measured success of each policy here and the command that measures it.
# Models: searchers lost in flight (a failure, a shoot-down) at 0.3 per searcher-hour: with 3 searchers that is
# one loss about every 1.1 h, so about one searcher lost in the first 1-2 h of a 5 h (50-step) episode.
schema_version: 1
name: attrition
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
attrition:
  rate_per_h: 0.3
