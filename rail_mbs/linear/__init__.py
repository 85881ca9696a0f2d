"""rail_mbs.linear."""
