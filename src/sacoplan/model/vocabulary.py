"""The closed vocabularies of spec §2.2–2.3: arrays, table types, events and their parameters.

Names are matched case-insensitively and written back in one canonical spelling, so that the
timeline, the header file and plan files agree whatever the user's capitalisation.
"""

from __future__ import annotations

from dataclasses import dataclass

ARRAYS: tuple[str, ...] = ("P1", "P2", "P3", "P4", "S1", "S2", "S3", "S4")
TABLE_TYPES: tuple[str, ...] = ("P", "L", "S", "E")
TABLE_TYPE_NAMES = {"P": "power", "L": "loads", "S": "shadowing", "E": "environment"}
SIDES: dict[str, tuple[str, ...]] = {"port": ARRAYS[:4], "stbd": ARRAYS[4:]}
ATTITUDES = ("XVV", "XPH", "YVV")
FRAMES = ("XPOP", "LVLH")
AXES = ("R", "P", "Y")

GREEN, YELLOW, RED = 0, 1, 2
COLOUR_NAMES = ("green", "yellow", "red")

SPACECRAFT = {"atv": "ATV", "orbiter": "Orbiter", "soyuz": "Soyuz", "progress": "Progress",
              "prog": "Progress"}
PORTS = {"sm": "SM", "dc1": "DC1", "fgb": "FGB"}
MANEUVER_TYPES = {"debris-avoidance": "debris-avoidance", "debris avoidance": "debris-avoidance",
                  "attitude": "attitude"}
PURGE_LOCATIONS = {"sm": "SM", "dc1": "DC1"}
DUMP_LOCATIONS = {"lab": "Lab", "orbiter": "Orbiter"}

# canonical event name -> parameter vocabularies, in order
EVENT_KINDS: dict[str, tuple[dict[str, str], ...]] = {
    "Approach": (SPACECRAFT,),
    "Docking": (SPACECRAFT, PORTS),
    "Undocking": (SPACECRAFT,),
    "Reboost": (),
    "Maneuver": (MANEUVER_TYPES,),
    "Prop Purge": (PURGE_LOCATIONS,),
    "Water Dump": (DUMP_LOCATIONS,),
    "Attitude Hold": (),
}
_KIND_BY_KEY = {name.lower().replace(" ", ""): name for name in EVENT_KINDS}
# the event in whose configuration a transition may still run (RULINGS §5)
ATTITUDE_HOLD = "Attitude Hold"
# events during which no joint may turn (RULINGS §5)
NO_TURN_KINDS = frozenset({"Docking", "Undocking", "Reboost", "Maneuver"})


@dataclass(frozen=True)
class EventName:
    """An event kind with its parameters; ``params is None`` means "any parameters"."""

    kind: str
    params: tuple[str, ...] | None

    def __str__(self) -> str:
        if not self.params:
            return self.kind
        return f"{self.kind} ({', '.join(self.params)})"

    def matches(self, other: EventName) -> bool:
        """Does this (header) name match the (timeline) event ``other``?"""
        return self.kind == other.kind and (self.params is None or self.params == other.params)


def parse_event_name(text: str, *, require_params: bool) -> EventName:
    """Read ``Docking (Soyuz, SM)``; raises ValueError naming what was expected."""
    raw = " ".join(text.split())
    head, _, rest = raw.partition("(")
    kind = _KIND_BY_KEY.get(head.strip().lower().replace(" ", ""))
    if kind is None:
        raise ValueError(
            f"unknown event name {head.strip()!r} (expected one of {', '.join(EVENT_KINDS)})"
        )
    vocabularies = EVENT_KINDS[kind]
    if not rest:
        if require_params and vocabularies:
            raise ValueError(f"event {raw!r} lacks its parameters ({kind} takes "
                             f"{len(vocabularies)})")
        return EventName(kind, None if vocabularies else ())
    if not rest.rstrip().endswith(")"):
        raise ValueError(f"event {raw!r}: unbalanced parenthesis")
    values = [v.strip() for v in rest.rstrip()[:-1].split(",") if v.strip()]
    if len(values) != len(vocabularies):
        raise ValueError(f"event {raw!r}: {kind} takes {len(vocabularies)} parameter(s), "
                         f"got {len(values)}")
    params = []
    for value, vocabulary in zip(values, vocabularies, strict=True):
        canonical = vocabulary.get(value.lower())
        if canonical is None:
            allowed = sorted(set(vocabulary.values()))
            raise ValueError(f"event {raw!r}: unknown parameter {value!r} "
                             f"(expected one of {', '.join(allowed)})")
        params.append(canonical)
    return EventName(kind, tuple(params))


def parse_thruster(text: str) -> str:
    """Canonical thruster value of an axis: ``ISS-SM``, ``ISS-CMG``, ``Docked Progress DC1``."""
    words = text.replace("/", " ").split()
    if len(words) == 1 and words[0].upper() in ("ISS-SM", "ISS-CMG"):
        return words[0].upper()
    if len(words) == 3 and words[0].lower() == "docked":
        craft = SPACECRAFT.get(words[1].lower())
        port = PORTS.get(words[2].lower())
        if craft and port:
            return f"Docked {craft} {port}"
    raise ValueError(f"unknown thruster {text!r} (expected ISS-SM, ISS-CMG or "
                     "'Docked <ATV|Orbiter|Soyuz|Progress> <SM|DC1|FGB>')")
