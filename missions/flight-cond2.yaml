# The paper's condition 2 made flyable: the mission to train on before flying in JSBSim.
# Same as missions/paper-cond2.yaml (printed Eq. 6/7 law, 3 searchers, 7-input state, PSw/EV with the
# paper's learner settings) except two fields:
#  - detection.rule: simultaneous (the default; written out here because it is the point of this mission):
#    searchers and UFV move at the same time and a detection is their distance at the same instant falling
#    to 50 km. The paper's rule compares the searchers' new positions with the UFV's old one, which no
#    aircraft can do (docs/sim-to-sim.md).
#  - searchers.turn: arc: a heading change is a roll-in then a 30 deg-bank turn, as the JSBSim aircraft fly it.
schema_version: 1
name: flight-cond2
seed: 1
searchers:
  turn: arc
detection:
  rule: simultaneous
state:
  condition: 2
training:
  episodes: 20000
