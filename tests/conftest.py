"""Test-suite settings.

`make test` (and so CI) sets ``HYPOTHESIS_PROFILE=ci``: property tests draw a
fixed, derandomised set of examples, so a CI run can never fail by luck of the
draw. Run pytest without it to explore fresh random examples locally.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))
