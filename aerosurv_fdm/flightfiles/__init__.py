"""Flight files: one in-memory record of a flown flight and the viewers' formats written from it.

Why: Tacview, Google Earth, QGroundControl and a browser each want their own file, but the flight they
show is one; every source (kinematic world, JSBSim, MAVLink fly, a tlog) fills the same `FlightRecord`
and every writer reads only that.
"""
