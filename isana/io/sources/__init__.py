"""Frame sources: bag replay, the simulator and live cameras behind one protocol."""
