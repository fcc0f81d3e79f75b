"""CAD floor plan to semantic map: grids, rooms, doors, hallways, topology, POIs (pure)."""
