"""Physical effects of the explicit stage, one file each.

An effect is a small object with a ``name`` and an ``acceleration(i)`` ti.func. The
explicit kernel (explicit.py) sums the active ones with ``ti.static``, so an effect the
scene does not use is never constructed, traced, compiled or launched.
"""
