"""Test-session settings."""

import os

# The tests check the compiled drivers; the interpreted first-run path (the default policy,
# see ballbalancer.compiled._tiers) has its own tests, which set the policy themselves.
os.environ.setdefault("BALLBALANCER_COMPILE", "foreground")
