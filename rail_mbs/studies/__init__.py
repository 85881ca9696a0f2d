"""rail_mbs.studies."""
