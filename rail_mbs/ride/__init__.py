"""rail_mbs.ride."""
