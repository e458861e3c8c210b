# The paper's condition 2 made flyable: the mission to train on before flying in JSBSim.
# Same as missions/paper-cond2.yaml (printed Eq. 6/7 law, 3 searchers, 7-input state, PSw/EV) except:
#  - detection.rule: simultaneous (the default; written out here because it is the point of this mission):
#    searchers and UFV move at the same time and a detection is their distance at the same instant falling
#    to 50 km. The paper's rule compares the searchers' new positions with the UFV's old one, which no
#    aircraft can do (docs/sim-to-sim.md).
#  - searchers.turn: arc: a heading change is a roll-in then a 30 deg-bank turn, as the JSBSim aircraft fly it.
# and the learning rate of the calibrated presets (300 x the automatic 1 / median sum phi^2): with the
# automatic one the 7-input network barely moves in 20 000 episodes (docs/calibration.md).
schema_version: 1
name: flight-cond2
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
