"""sapomdp: shared-autonomy robot control with POMDPs.

The package is layered so data flows one way: ``core`` (pure NumPy POMDP machinery) ←
``solvers`` ← ``autonomy`` (the shared-autonomy domain) ← ``robot`` / ``teleop`` / ``ros`` /
``experiments`` ← ``cli``.

Importing it registers the Gymnasium ids ``sapomdp/SharedAutonomy-v0`` and
``sapomdp/SharedAutonomyContinuous-v0`` (when gymnasium is imported; see
:mod:`sapomdp.registration`).
"""

from sapomdp.registration import register_when_gymnasium_is_imported

__version__ = "0.1.0"

register_when_gymnasium_is_imported()
