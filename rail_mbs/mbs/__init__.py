"""rail_mbs.mbs."""
