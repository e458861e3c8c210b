"""Worlds: the `World` protocol, the paper's kinematics, seeded episodes and the JSBSim backend."""
