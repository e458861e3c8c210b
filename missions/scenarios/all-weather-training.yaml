# The all-weather MAPPO team: the flight-cond2 mission (missions/flight-cond2.yaml, its fields copied here) trained
# across every scenario preset at once. Episode k of the run flies in scenario k mod 9 of the list below (the
# base mission with that preset's weather, sensing, comms and attrition sections), so every rollout of
# mappo.envs episodes holds all nine in equal shares. Evaluated as it is, this mission is calm flight-cond2;
# evaluate the trained team on a preset with `aerosurv evaluate scenarios/windy --policy RUN_FOLDER`.
# The budget is the calm team's of docs/mappo.md (400 000 episodes), so the two teams are compared at equal cost.
#   aerosurv train scenarios/all-weather-training --out runs/all-weather
schema_version: 1
name: all-weather-training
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
  learner: mappo
  episodes: 20000
  scenarios: [calm, windy, gusty, storm, noisy-radar, late-radar, lossy-link, attrition, all]
mappo:
  episodes: 400000
