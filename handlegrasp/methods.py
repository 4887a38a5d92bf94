"""The handle methods ``plan_grasp(..., handle_method=...)`` offers, by name.

A light module (numpy-free) so the command line can list them without importing the pipeline;
:mod:`handlegrasp.handle.choose` applies them.
"""

from __future__ import annotations

__all__ = ["HANDLE_METHODS", "DEFAULT_METHOD"]

#: name -> what decides the pairs of parts
HANDLE_METHODS = {
    "paper": "the 16-5-1 network on the 8-number codes alone (paper IV)",
    "thin-part": "the network, with the thin-part rule (a blade or shaft is not the grip)",
    "geometric": "the network, with the thin-part rule and the stand-out rule (a slim grip "
                 "standing out of a bulky body)",
}
DEFAULT_METHOD = "geometric"
