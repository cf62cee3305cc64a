"""famsec mission: the five-factor report for one mission, from the command line.

``famsec mission`` (:mod:`famsec_mission.cli`) turns its options into one
:class:`~famsec_core.assessment.Assessment` (one candidate; the VIP escort and its
command interpreter unless other ones are named) and prints the candidate's
:class:`~famsec_core.SelfConfidenceReport` with x_I, x_M, x_Q, x_O and x_P, each factor
without evidence left out with a note. In Python, build the Assessment directly
(``examples/five_factor_report.py``).
"""

from __future__ import annotations
