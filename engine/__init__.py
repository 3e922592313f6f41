"""Emphasis engine: skeletons, keyframes, the paper's emphasis method, file formats.

numpy only, no scipy (Blender ships none). Nothing here imports Qt, pyqtgraph or moderngl
(tests enforce both), so every computation the studio shows is also available headless.
"""
