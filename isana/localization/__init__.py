"""Control-point alignment of odometry to the map and place lookup with hysteresis (pure)."""
