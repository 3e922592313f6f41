"""What makes an edit cheap: the record of what an edit changed and the rule for when
recomputing everything is cheaper than splicing.

:class:`~engine.incremental.change.MotionChange` is computed once per edit (from the
motion before and after) and read by angle emphasis, the sample plan's splice, the
effective-site flags, the site controls and the Cartoon Animation Filter's refilter.
It imports :mod:`engine.model` only, so every engine layer may import it.
"""
