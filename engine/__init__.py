"""Emphasis engine: skeletons, keyframes, the paper's emphasis method, file formats.

Pure numpy/scipy. Nothing here imports Qt, pyqtgraph or moderngl (a test enforces
it), so every computation the studio shows is also available headless.
"""
