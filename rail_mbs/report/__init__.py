"""rail_mbs.report."""
