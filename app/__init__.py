"""Emphasis Studio: the desktop application and the command line (Qt, pyqtgraph, moderngl)."""
