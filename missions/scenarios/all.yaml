# Scenario preset 'all': the flight-cond2 mission (missions/flight-cond2.yaml: condition 2, simultaneous
# detection, arc turns, the calibrated PSw/EV learning rate; its fields are copied here, a mission file has no
# inheritance) plus the operating conditions at the end of this file, the only difference. docs/scenarios.md has the
# meaning of every knob, the measured success of each policy here and the command that measures it.
# Models: every degradation at once, each at a milder level than its own preset: 15 m/s wind from a random
# direction, moderate turbulence (MIL-F-8785C / MIL-HDBK-1797), a radar with pd 0.7, 10 km and 10 deg errors,
# a scan every 2 steps, 1 step late, searchers that detect with probability 0.8, 10 % of the commands lost,
# and searchers lost at 0.2 per searcher-hour.
schema_version: 1
name: all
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
  turbulence: moderate
sensing:
  radar_pd: 0.7
  radar_sigma_km: 10.0
  radar_heading_sigma_deg: 10.0
  radar_period_steps: 2
  radar_latency_steps: 1
  searcher_pd: 0.8
comms:
  command_loss: 0.1
attrition:
  rate_per_h: 0.2
