# Scenario preset 'gusty': the flight-cond2 mission (missions/flight-cond2.yaml: condition 2, simultaneous
# detection, arc turns, the calibrated PSw/EV learning rate; its fields are copied here, a mission file has no
# inheritance) plus the operating conditions at the end of this file, the only difference. docs/scenarios.md has the
# meaning of every knob, the measured success of each policy here and the command that measures it.
# Models: a 10 m/s wind (about 20 kt) from a random direction with moderate turbulence. The severity names are
# the MIL-F-8785C / MIL-HDBK-1797 turbulence levels (light / moderate / severe: the probability-of-exceedance
# levels JSBSim's Milspec model takes); the kinematic world's perturbations are fitted to what the JSBSim
# aircraft fly at that level (world/turbulence.py, tools/fit_turbulence.py).
schema_version: 1
name: gusty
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
  wind_speed_ms: 10.0
  wind_from: random
  turbulence: moderate
