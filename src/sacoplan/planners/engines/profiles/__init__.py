"""Engine profiles: every change an engine's problems get, and why, one module per engine that
needs one (docs/planners.md, "Engine profiles").

- ``transform``: ``Transform`` (a problem → problem change with a ``CompilerResult`` that maps
  a plan back, as UP's compilers), ``apply_transforms``, ``map_plan_back``, ``TransformError``.
- ``reading``: the engines' reading of the compiled model every UP engine starts from (action
  costs or none, dead actions and unused fluents left out).
- ``tamer`` (closed end, narrowing, search guide), ``aries`` (grounding, planning horizon),
  ``kairos`` (the quiet horizon), ``lpg`` (padded horizons, its plans in PDDL 2.1's time);
  ``ground``: the grounding Aries' and TAMER's horizons share.

The transforms find the model's facts by the domain's handles (``sacoplan.pddl.domain``) and
raise when they find nothing to change where they expected something. Nothing here imports UP
or the compiler at module level: the engine worker imports the profiles with
``factory.ENGINES``, and LPG's worker must stay light.
"""
