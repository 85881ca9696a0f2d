"""rail_mbs.sweep."""
