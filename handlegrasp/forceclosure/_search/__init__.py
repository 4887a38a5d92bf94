"""The n-th finger search (private): which candidate contacts close the grasp of ``n - 1``
given ones, every True carrying a Proposition 3 certificate.

``candidates`` runs the stages; ``facets`` (the screen of proven facets of ``pos(W')``),
``fastpath`` (bases that certified earlier candidates) and ``walk`` (simplex pivots toward the
target) are its parts. The public entry is :func:`handlegrasp.forceclosure.closing_candidates`.
"""

from __future__ import annotations

from .candidates import closing_candidates

__all__ = ["closing_candidates"]
