"""The shared renderer: moderngl drawing of the side-by-side figures, used by the
studio's viewport and, through a standalone EGL context, by the command line.

No Qt here: the studio hands in its own context and framebuffer.
"""
