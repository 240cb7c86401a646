"""What each command's ``--report`` page shows: which stories, which facts.

- ``energy plan``: the ground's plan fully instantiated (every activity activated, as Figure 9b
  prints it) and the onboard's run of the synthetic plan against the scenario's ``[actual]``
  profile (as Figure 10 traces it);
- ``energy onboard``: that run for a given synthetic plan (``--instantiate``: the fully
  instantiated plan instead);
- ``energy simulate``: the distribution, over the runs, of what the hybrid plan carried out
  beyond the robust one, and each run's lowest energy.
"""

from __future__ import annotations

import plotly.graph_objects as go

from sacoplan.energy.ground import GroundPlan
from sacoplan.energy.onboard import OnboardResult, run_onboard
from sacoplan.energy.report import gain_figure, render_page, story_section
from sacoplan.energy.rules import activity, instantiate
from sacoplan.energy.scenario import Scenario
from sacoplan.energy.simulate import Report
from sacoplan.energy.story import story
from sacoplan.energy.tc import BasicTC, SyntheticTC


def _scenario_facts(sc: Scenario, source: str) -> list[tuple[str, str]]:
    return [("scenario", source), ("horizon", f"[{sc.start}, {sc.end}]"),
            ("energy", f"Emin {sc.system.emin:g}, Emax {sc.system.emax:g}, E0 {sc.e0:g}, "
                       f"final at least {sc.e_final:g}"),
            ("nights", ", ".join(f"[{a}, {b}]" for a, b in sc.system.nights) or "none")]


def _plan_facts(plan: list[SyntheticTC]) -> tuple[str, str]:
    n_opt = sum(1 for s in plan if not s.mandatory)
    return ("synthetic plan", f"{len(plan) - n_opt} mandatory, {n_opt} optional activities")


def _instantiated(sc: Scenario, plan: list[SyntheticTC]) -> list[BasicTC]:
    acts = [activity(s, sc.system, sc.ground_rules.delete) for s in plan]
    return instantiate(acts, sc.system, sc.ground_rules, sc.start)


def _run_section(sc: Scenario, plan: list[SyntheticTC], res: OnboardResult, latency: int):
    title = (f"onboard run, latency {latency}, {len(res.accepted)} accepted, "
             f"{len(res.rejected)} rejected, {len(res.sent)} TCs sent")
    st = story(sc, plan, res.sent, title, result=res)
    return story_section(st, "Onboard run against the actual profile (as Figure 10 traces it)")


def plan_page(sc: Scenario, g: GroundPlan, source: str) -> str:
    """``energy plan --report``: the plan as the ground instantiates it, and as the onboard
    runs it against the scenario's actual profile."""
    tcs = _instantiated(sc, g.synthetic)
    full = story(sc, g.synthetic, tcs, "ground plan, every activity activated")
    res = run_onboard(sc, g.synthetic)
    facts = [*_scenario_facts(sc, source), _plan_facts(g.synthetic),
             ("rejected candidates", ", ".join(c.name for c in g.rejected) or "none")]
    return render_page(f"sacoplan energy plan: {source}", facts, [
        story_section(full, "Fully instantiated plan (as Figure 9b prints it)"),
        _run_section(sc, g.synthetic, res, sc.latency)])


def onboard_page(sc: Scenario, plan: list[SyntheticTC], res: OnboardResult, source: str,
                 latency: int | None = None) -> str:
    """``energy onboard --report``: the onboard's run of ``plan``."""
    lat = sc.latency if latency is None else latency
    return render_page(f"sacoplan energy onboard: {source}",
                       [*_scenario_facts(sc, sc.source), _plan_facts(plan)],
                       [_run_section(sc, plan, res, lat)])


def instantiated_page(sc: Scenario, plan: list[SyntheticTC], tcs: list[BasicTC],
                      source: str) -> str:
    """``energy onboard --instantiate --report``: the fully instantiated plan."""
    st = story(sc, plan, tcs, "every activity activated")
    return render_page(f"sacoplan energy onboard --instantiate: {source}",
                       [*_scenario_facts(sc, sc.source), _plan_facts(plan)],
                       [story_section(st, "Fully instantiated plan (as Figure 9b prints it)")])


def _min_energy_figure(rep: Report) -> go.Figure:
    runs = list(range(1, rep.runs + 1))
    fig = go.Figure([
        go.Scatter(x=runs, y=rep.robust["emin"], mode="markers", name="robust",
                   meta="min-robust", marker={"color": "#555555"}),
        go.Scatter(x=runs, y=rep.hybrid["emin"], mode="markers", name="hybrid",
                   meta="min-hybrid", marker={"color": "#08519c"}),
        go.Scatter(x=[0.5, rep.runs + 0.5], y=[rep.emin, rep.emin], mode="lines",
                   name=f"Emin {rep.emin:g}", meta="emin", line={"color": "#c0392b"}),
    ])
    fig.update_layout(title={"text": "lowest energy of each run", "x": 0.01}, height=380,
                      xaxis={"title": "run"}, yaxis={"title": "energy"})
    return fig


def simulate_page(rep: Report, source: str | None) -> str:
    """``energy simulate --report``: the hybrid plan's gain over the robust one, run by run."""
    j = rep.to_json()
    facts = [("scenario", source or f"generated day (seed {rep.seed})"),
             ("runs", f"{rep.runs}, seed {rep.seed}"),
             ("plan", f"{rep.mandatory} mandatory, {rep.optional} optional activities"),
             ("robust", f"{j['robust']['acquisitions_mean']:.2f} acquisitions, "
                        f"{j['robust']['downloads_mean']:.2f} downloads on average"),
             ("hybrid", f"{j['hybrid']['acquisitions_mean']:.2f} acquisitions, "
                        f"{j['hybrid']['downloads_mean']:.2f} downloads on average, "
                        f"{j['hybrid']['mandatory_lost_total']} mandatory lost")]
    gain = gain_figure(rep.robust["acq"], rep.hybrid["acq"], rep.robust["dl"],
                       rep.hybrid["dl"])
    note = ('<p class="note">Each run meets one sampled actual profile with both plans: the '
            'robust plan (phase 1, as the ground instantiates it) and the hybrid plan (phases '
            '1 and 2, run by the onboard loop). Bars count the runs by how many more '
            'activities the hybrid plan carried out.</p>')
    return render_page(f"sacoplan energy simulate: {facts[0][1]}", facts, [
        ("Gain of the hybrid plan", note, gain),
        ("Lowest energy", '<p class="note">Each run\'s lowest actual energy, both plans.</p>',
         _min_energy_figure(rep))])
