"""Plan validator: simulates every joint through the horizon and checks docs/rules.md.

``validate_plan(instance, actions, prefs)`` returns a ``ValidationReport`` (violations with rule
ids from ``rules/ids.py``, the preference levels and score, the judged state of every
configuration). See docs/validator.md.
"""

from sacoplan.validate.core import validate_plan, validate_plan_text
from sacoplan.validate.report import (
    JudgedConfiguration,
    JudgedJoint,
    PlanViolation,
    ValidationReport,
)

__all__ = ["validate_plan", "validate_plan_text", "ValidationReport", "PlanViolation",
           "JudgedConfiguration", "JudgedJoint"]
