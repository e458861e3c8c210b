"""Searcher aircraft configurations for JSBSim (`*.yaml`), installed as the data package `aerosurv_fdm.aircraft`."""
