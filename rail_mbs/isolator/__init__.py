"""rail_mbs.isolator."""
