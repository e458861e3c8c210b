"""aerosurv_fdm: cooperative searcher UAVs against an evading target, trained kinematically, flown in JSBSim."""

__version__ = "0.1.0"
