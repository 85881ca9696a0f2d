"""rail_mbs.vehicle."""
