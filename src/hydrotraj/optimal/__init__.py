"""Time-optimal timing along a joint path (TOPP-RA), confirmed by the verdict.

- :mod:`.grid`: the path grid, refined towards the rest-to-rest ends;
- :mod:`.rows`: every speed-dependent limit as linear constraints on (s̈, ṡ²);
- :mod:`.topp_ra`: TOPP-RA on those rows, each stage's LP in closed form;
- :mod:`.toppra_solve`: toppra on the same rows (the cross-check in the tests);
- :mod:`.solve`: the profile (power limits re-linearised until they settle) and its dense
  re-check through :func:`~hydrotraj.evaluation.evaluate`;
- :mod:`.active`: which limit sets the pace where;
- :mod:`.run`: one path's time-optimal run beside its uniform timing.
"""
