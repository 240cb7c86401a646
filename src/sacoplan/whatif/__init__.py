"""What-if analysis: changes to an instance as records, applied as a pure function, and the
comparison of a plan before and after (docs/whatif.md). ``sacoplan sweep`` builds on the same
records."""

from sacoplan.whatif.apply import apply_changes, changed_preferences
from sacoplan.whatif.changes import (
    CancelEvent,
    Change,
    InsertEvent,
    MoveEvent,
    PreferencesChange,
    StuckJoint,
    changes_from_table,
    parse_cancel,
    parse_insert,
    parse_move,
    parse_stuck,
    read_preferences_change,
)

__all__ = ["CancelEvent", "Change", "InsertEvent", "MoveEvent", "PreferencesChange",
           "StuckJoint", "apply_changes", "changed_preferences", "changes_from_table",
           "parse_cancel", "parse_insert", "parse_move", "parse_stuck",
           "read_preferences_change"]
