"""windpath's version: the one place it is written (pyproject.toml reads it from here).

A constant rather than ``importlib.metadata.version``, which costs 50 ms of every command's
start-up to import and also answers for a source tree that was never installed.
"""

__version__ = "0.1.0"
