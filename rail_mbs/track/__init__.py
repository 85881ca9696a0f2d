"""rail_mbs.track."""
