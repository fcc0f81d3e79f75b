"""One module per ``isana`` subcommand; each defines ``register(subparsers)``.

Rules for a command module: import only the standard library at top level (``isana --help``
must stay fast), put heavy imports inside ``run``, raise :class:`isana.errors.IsanaError`
for bad input (the CLI prints one line and exits 2).
"""
