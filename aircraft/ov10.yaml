# Searcher aircraft configuration: the shipped JSBSim OV-10 Bronco flown as a 300 km/h searcher.
# See README.md in this folder for why these values.
model: OV10              # JSBSim model, loaded from the jsbsim package's own aircraft data
throttle_start: 0.8      # throttle set before the 2 s spool-up that precedes the trim
stall_guard_tas_ms: 60.0 # below this true airspeed the flight is aborted as a stall
