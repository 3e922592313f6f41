"""The editing rules of the studio's curve editor, without Qt (issue 12).

Every rule is a pure function or a small frozen record on :class:`~engine.model.motion.Motion`:
key selection (:mod:`engine.edits.selection`), the drag session
(:mod:`engine.edits.drag`), key commands (:mod:`engine.edits.keys`), which channels
are shown and editable (:mod:`engine.edits.channels`), where a setting applies
(:mod:`engine.edits.scopes`), and single control points and baking
(:mod:`engine.edits.sites`), per-key interpolation (:mod:`engine.edits.interpolation`), modal
grab / scale / rotate with pivots and the normalised view's mapping (:mod:`engine.edits.transform`)
and the snapping commands (:mod:`engine.edits.snapping`). The studio only maps input onto them.
"""
