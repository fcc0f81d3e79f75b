"""ISANA console app: the Textual trainer, field console and review, and the plain line mode."""
