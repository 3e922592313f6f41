"""The ``emphasis`` command line."""
