"""The JSBSim backend: aircraft, autopilot and `JsbsimWorld` (import its modules; jsbsim loads only then)."""
