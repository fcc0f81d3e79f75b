"""``python -m isana`` runs the command line."""

from isana.cli import entry_point

entry_point()
