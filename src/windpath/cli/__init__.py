"""The ``windpath`` command line: one module per command, all registered in :mod:`.main`."""
