"""Side effects at the edges: floor plans, bags, depth images, map files, sources and logs."""
