"""The desktop studio (PySide6 + pyqtgraph + moderngl)."""
