"""Speech synthesis backends behind one small protocol, chosen by name."""
