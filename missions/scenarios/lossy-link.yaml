# Scenario preset 'lossy-link': the flight-cond2 mission (missions/flight-cond2.yaml: condition 2, simultaneous
# detection, arc turns, the calibrated PSw/EV learning rate; its fields are copied here, a mission file has no
# inheritance) plus the operating conditions at the end of this file, the only difference. docs/scenarios.md has the
# meaning of every knob, the measured success of each policy here and the command that measures it.
# Models: a command link that drops 20 % of the searchers' commands (interference, range, terrain masking);
# a searcher whose command is lost holds its course for that step.
schema_version: 1
name: lossy-link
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
comms:
  command_loss: 0.2
