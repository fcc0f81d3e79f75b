"""Speech recognition backends behind one small protocol, chosen by name."""
