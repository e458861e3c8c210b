# Scenario preset 'noisy-radar': the flight-cond2 mission (missions/flight-cond2.yaml: condition 2, simultaneous
# detection, arc turns, the calibrated PSw/EV learning rate; its fields are copied here, a mission file has no
# inheritance) plus the operating conditions at the end of this file, the only difference. docs/scenarios.md has the
# meaning of every knob, the measured success of each policy here and the command that measures it.
# Models: a surveillance radar at the edge of its coverage. A 2-D radar's track error grows with range
# (azimuth error times range): about 2 deg of track azimuth error at 300 km is 10 km per axis; the track's
# heading is good to 15 deg (1 sigma); 30 % of scans (radar_pd 0.7) do not update the track (a low-flying,
# small target). The figures are plausible round values, not the data of one radar.
schema_version: 1
name: noisy-radar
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
  radar_pd: 0.7
  radar_sigma_km: 10.0
  radar_heading_sigma_deg: 15.0
