"""rail_mbs.absorber."""
