"""Chain of thought written from the symbolic trace: every statement is a fact the simulator confirms.

For each step of a valid plan the text gives
- plan explanation: the goal facts the action achieves, or the precondition of
  a later step it provides (read off the trace, not guessed);
- state-transition check: every precondition, stated and confirmed, and the
  effects as the change between the two states;
- alternative exploration: other applicable actions, what they would change,
  and a reason they were not taken (undoes a goal fact, blocks the chosen
  action, achieves nothing the goal or the plan needs, ...);
- failure backtracking: a tempting action (one that achieves a goal fact at
  once, or the first alternative) tried, the precondition of the plan's next
  action it breaks (or the goal fact it undoes) shown, and undone.

Every atom-level statement is also kept as a :class:`Claim` so tests (and the
stage, before keeping a record) can check the text against the simulator.
Phrasings are drawn with the record's own random generator so a model does not
learn one sentence.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from pipeline.pddl.ground import GroundAction, StripsTask, format_atom, parse_atom, parse_literal
from pipeline.pddl.validate import simulate


@dataclass(frozen=True)
class Claim:
    """The text says ``atom`` has truth ``value`` in trace state ``state`` (after ``hypothetical``, if set)."""

    step: int  # 0-based plan step the statement belongs to
    state: int  # index into the trace: 0 is the initial state, k+1 the state after step k
    atom: str
    value: bool
    kind: str  # precondition | effect | goal | alternative | backtrack
    hypothetical: str | None = None  # an action applied to the trace state first (alternatives)


@dataclass
class TemplateCot:
    sections: list[str]  # intro, one per step, conclusion
    plan: list[str]
    claims: list[Claim] = field(default_factory=list)

    @property
    def reasoning(self) -> str:
        return "\n\n".join(self.sections)

    @property
    def text(self) -> str:
        return assemble(self.reasoning, self.plan)


def assemble(reasoning: str, plan: list[str]) -> str:
    """An assistant answer: the reasoning, then the plan inside <FINAL> tags (the evaluation prompt's format)."""
    body = "".join(f"{a}\n" for a in plan)
    return f"{reasoning.rstrip()}\n\n<FINAL>\n{body}</FINAL>"


def _atoms(task: StripsTask, mask: int) -> list[str]:
    return sorted(format_atom(task.atoms[i]) for i in range(mask.bit_length()) if mask >> i & 1)


def _be(items: list[str], singular: str = "is", plural: str = "are") -> str:
    return singular if len(items) == 1 else plural


def _join(items: list[str]) -> str:
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


class _Writer:
    def __init__(
        self,
        task: StripsTask,
        plan: list[str],
        states: list[int],
        rng: random.Random,
        optimal: bool,
        alternatives: int,
        backtrack: float,
    ):
        self.t, self.plan, self.states, self.rng = task, plan, states, rng
        self.optimal, self.n_alt, self.p_back = optimal, alternatives, backtrack
        self.actions = [self._ground(a) for a in plan]
        self.claims: list[Claim] = []
        self.goal_pos = list(task.goal_pos)
        self.goal_neg = list(task.goal_neg)
        self.goal_mask = task.mask(self.goal_pos)

    def _ground(self, text: str) -> GroundAction:
        return self.t.instantiate(*parse_atom(text))

    def pick(self, *options: str) -> str:
        return self.rng.choice(options)

    def claim(
        self,
        step: int,
        state: int,
        atom: str,
        value: bool,
        kind: str,
        hyp: str | None = None,
    ) -> str:
        self.claims.append(Claim(step, state, atom, value, kind, hyp))
        return atom

    # ---- goal bookkeeping -------------------------------------------------------------------
    def goal_status(self, state: int) -> tuple[list[str], list[str]]:
        """(satisfied, unsatisfied) goal literals in a state."""
        sat, unsat = [], []
        for a in self.goal_pos:
            (sat if self.t.holds(state, a) else unsat).append(format_atom(a))
        for a in self.goal_neg:
            (unsat if self.t.holds(state, a) else sat).append(f"(not {format_atom(a)})")
        return sat, unsat

    def goal_literal_claims(self, step: int, state_index: int, literals: list[str], kind: str = "goal") -> None:
        state = self.states[state_index]
        for lit in literals:
            atom = parse_literal(lit)[1]
            self.claim(step, state_index, format_atom(atom), self.t.holds(state, atom), kind)

    # ---- sections ---------------------------------------------------------------------------
    def intro(self) -> str:
        sat, unsat = self.goal_status(self.states[0])
        goal = sat + unsat
        lines = [
            self.pick(
                f"The goal asks for {len(goal)} fact{_be(goal, '', 's')}: {_join(goal)}.",
                f"Goal: {_join(goal)}.",
                f"To finish, these must all be true: {_join(goal)}.",
            )
        ]
        if sat:
            self.goal_literal_claims(-1, 0, sat)
            lines.append(
                self.pick(
                    f"In the initial state {_join(sat)} already {_be(sat, 'holds', 'hold')}.",
                    f"Already satisfied at the start: {_join(sat)}.",
                )
            )
        if unsat:
            self.goal_literal_claims(-1, 0, unsat)
            lines.append(
                self.pick(
                    f"Still missing: {_join(unsat)}.",
                    f"Not yet true: {_join(unsat)}.",
                    f"What remains to achieve: {_join(unsat)}.",
                )
            )
        n = len(self.plan)
        if n == 0:
            lines.append("Nothing has to be done: the empty plan already reaches the goal.")
        else:
            lines.append(
                self.pick(
                    f"I will build the plan step by step ({n} steps), checking each action's preconditions "
                    "against the current state and applying its effects.",
                    f"Let me work through it one action at a time ({n} actions), confirming preconditions and "
                    "tracking how the state changes.",
                    f"The plan takes {n} step{'' if n == 1 else 's'}. "
                    "For each one I check that the action is possible and update the state.",
                )
            )
        return " ".join(lines)

    def why(self, k: int) -> str:
        """Plan explanation: which goal facts the step achieves, or which later step needs what it provides."""
        t, s0, s1, _a = self.t, self.states[k], self.states[k + 1], self.actions[k]
        achieved = [g for g in self.goal_status(s1)[0] if g not in self.goal_status(s0)[0]]
        parts = []
        if achieved:
            self.goal_literal_claims(k, k + 1, achieved)
            parts.append(
                self.pick(
                    f"It achieves the goal fact{_be(achieved, '', 's')} {_join(achieved)}.",
                    f"This makes {_join(achieved)} true, which the goal requires.",
                    f"Doing it satisfies {_join(achieved)} from the goal.",
                )
            )
        gained = s1 & ~s0
        for j in range(k + 1, len(self.actions)):
            # What step j needs that this step provided and that nothing in between provided again.
            needed = gained & self.actions[j].pre
            between = 0
            for i in range(k + 1, j):
                between |= self.states[i + 1] & ~self.states[i]
            needed &= ~between
            if needed:
                atoms = _atoms(t, needed)
                parts.append(
                    self.pick(
                        f"It provides {_join(atoms)}, which step {j + 1} {self.plan[j]} needs.",
                        f"Later, {self.plan[j]} (step {j + 1}) depends on {_join(atoms)}, "
                        "and this action makes it true.",
                        f"This sets up {_join(atoms)} for step {j + 1} ({self.plan[j]}).",
                    )
                )
                break
        if not parts:
            lost = s0 & ~s1
            later_neg = [j for j in range(k + 1, len(self.actions)) if lost & self.actions[j].neg]
            if later_neg:
                j = later_neg[0]
                parts.append(
                    f"It makes {_join(_atoms(t, lost & self.actions[j].neg))} false, "
                    f"which step {j + 1} {self.plan[j]} requires."
                )
            else:
                parts.append(
                    self.pick(
                        "It achieves no goal fact and no later step needs what it provides: "
                        "this plan takes a detour here.",
                        "Nothing later depends on it and it satisfies no goal fact; it is a detour of this plan.",
                    )
                )
        return " ".join(parts)

    def check(self, k: int) -> str:
        """State-transition check: every precondition confirmed, then the effects."""
        t, a, s0, s1 = self.t, self.actions[k], self.states[k], self.states[k + 1]
        schema = t.schemas[a.name]
        pos = [self.claim(k, k, format_atom(la.bind(a.args)), True, "precondition") for la in schema.pre_pos]
        neg = [format_atom(la.bind(a.args)) for la in schema.pre_neg]
        for atom in neg:
            self.claim(k, k, atom, False, "precondition")
        pre = []
        if pos:
            pre.append(
                self.pick(
                    f"Preconditions: {', '.join(p + ' holds' for p in pos)}.",
                    f"Its precondition{_be(pos, '', 's')} {_join(pos)} {_be(pos, 'is', 'are all')} "
                    "true in the current state.",
                    f"Check: {' '.join(p + ' ✓' for p in pos)}.",
                )
            )
        if neg:
            pre.append(f"It also needs {_join(neg)} to be false, and {'they are' if len(neg) > 1 else 'it is'}.")
        if not pre:
            pre.append("It has no preconditions.")
        added = [self.claim(k, k + 1, x, True, "effect") for x in _atoms(t, s1 & ~s0)]
        removed = [self.claim(k, k + 1, x, False, "effect") for x in _atoms(t, s0 & ~s1)]
        eff = []
        if added:
            eff.append(
                self.pick(
                    f"Now true: {_join(added)}.",
                    f"After it, {_join(added)} {_be(added, 'becomes', 'become')} true.",
                    f"It adds {_join(added)}.",
                )
            )
        if removed:
            eff.append(
                self.pick(
                    f"No longer true: {_join(removed)}.",
                    f"It removes {_join(removed)}.",
                    f"{_join(removed)} {_be(removed, 'becomes', 'become')} false.",
                )
            )
        if not eff:
            eff.append("The state does not change.")
        return " ".join(pre + eff)

    def _alternative_facts(self, k: int, alt: GroundAction) -> tuple[int, list[str]]:
        """The state after ``alt`` instead of step k, and why it is worse (statements, with claims made)."""
        t, s0, chosen = self.t, self.states[k], self.actions[k]
        s_alt = alt.apply(s0)
        reasons = []
        sat0 = set(self.goal_status(s0)[0])
        undone = [g for g in sat0 if g not in self.goal_status(s_alt)[0]]
        if undone:
            for g in undone:
                self._hyp_literal(k, alt, g, False)
            reasons.append(f"it would undo {_join(undone)}, which the goal needs")
        new_goals = [g for g in self.goal_status(s_alt)[0] if g not in sat0]
        if new_goals and not reasons:
            for g in new_goals:
                self._hyp_literal(k, alt, g, True)
            when = self._achieved_at(new_goals[0])
            if when is not None:
                reasons.append(f"the plan I follow makes {new_goals[0]} true at step {when + 1}")
        if not reasons:
            # Useless: nothing it adds is a goal atom or a precondition of any remaining step of the plan.
            needed = self.goal_mask | 0
            for a in self.actions[k:]:
                needed |= a.pre
            if not s_alt & ~s0 & needed:
                reasons.append("nothing it adds is a goal fact or a precondition of the remaining steps")
        if not reasons and not chosen.applicable(s_alt):
            broken = _atoms(t, chosen.pre & ~s_alt)
            for x in broken:
                self.claim(k, k, x, False, "alternative", alt.text)
            if broken:
                reasons.append(
                    f"after it {self.plan[k]} would no longer be possible, since {_join(broken)} would be false"
                )
        return s_alt, reasons

    def _hyp_literal(self, k: int, alt: GroundAction, literal: str, satisfied: bool) -> None:
        positive, atom = parse_literal(literal)
        # (not p) is satisfied exactly when p is false
        self.claim(k, k, format_atom(atom), satisfied == positive, "alternative", alt.text)

    def _achieved_at(self, literal: str) -> int | None:
        """The plan step after which ``literal`` holds for good, or None."""
        when = None
        for i in range(len(self.plan)):
            holds = literal in self.goal_status(self.states[i + 1])[0]
            if holds and when is None:
                when = i
            elif not holds:
                when = None
        return when

    def explore(self, k: int) -> tuple[str, set[str]]:
        """Alternative exploration and, sometimes, failure backtracking for step k; also the actions mentioned."""
        t, s0, chosen = self.t, self.states[k], self.actions[k]
        others = [a for a in t.applicable(s0) if a.text != chosen.text]
        if not others:
            return self.pick(
                f"No other action is possible here, so {self.plan[k]} is the only choice.",
                "It is the only applicable action in this state.",
            ), set()
        parts: list[str] = []
        mentioned: set[str] = set()
        # Failure backtracking: prefer an action that looks good now (achieves a goal fact) but breaks the plan.
        if self.rng.random() < self.p_back:
            sat0 = set(self.goal_status(s0)[0])
            tempting = [a for a in others if set(self.goal_status(a.apply(s0))[0]) - sat0]
            for alt in tempting + self.rng.sample(others, len(others)):
                s_alt = alt.apply(s0)
                broken = _atoms(t, chosen.pre & ~s_alt)
                undone = [g for g in sat0 if g not in self.goal_status(s_alt)[0]]
                if not broken and not undone:
                    continue
                mentioned.add(alt.text)
                lure = ""
                gains = [g for g in self.goal_status(s_alt)[0] if g not in sat0]
                if gains:
                    for g in gains:
                        self._hyp_literal(k, alt, g, True)
                    lure = f" It is tempting because it makes {_join(gains)} true right away."
                if broken:
                    for x in broken:
                        self.claim(k, k, x, False, "backtrack", alt.text)
                    trouble = (
                        f"then {self.plan[k]} needs {_join(broken)}, which would be false, so the plan "
                        f"could not go on without extra steps to restore it"
                    )
                else:
                    for g in undone:
                        self._hyp_literal(k, alt, g, False)
                    trouble = f"then {_join(undone)} would be undone and would have to be achieved again"
                parts.append(
                    self.pick(
                        f"Suppose I tried {alt.text} instead.{lure} Its preconditions hold, but {trouble}. "
                        f"So this line does not work as planned: I undo {alt.text} and go back to the state before it.",
                        f"What about {alt.text}?{lure} Trying it: {trouble}. So I backtrack, undoing {alt.text}, "
                        "and return to the previous state.",
                    )
                )
                break
        pool = [a for a in others if a.text not in mentioned]
        for alt in self.rng.sample(pool, min(self.n_alt, len(pool))):
            mentioned.add(alt.text)
            s_alt, reasons = self._alternative_facts(k, alt)
            gains = [self.claim(k, k, x, True, "alternative", alt.text) for x in _atoms(t, s_alt & ~s0)]
            losses = [self.claim(k, k, x, False, "alternative", alt.text) for x in _atoms(t, s0 & ~s_alt)]
            change = []
            if gains:
                change.append(f"make {_join(gains)} true")
            if losses:
                change.append(f"make {_join(losses)} false")
            what = " and ".join(change) or "change nothing"
            why_not = f", but {reasons[0]}" if reasons else ""
            parts.append(
                self.pick(
                    f"Another option is {alt.text}: it would {what}{why_not}.",
                    f"{alt.text} is also applicable; it would {what}{why_not}.",
                    f"I could instead do {alt.text}, which would {what}{why_not}.",
                )
            )
        return " ".join(parts), mentioned

    def progress(self, k: int) -> str:
        sat, unsat = self.goal_status(self.states[k + 1])
        total = len(sat) + len(unsat)
        if not unsat:
            return self.pick(
                "Every goal fact now holds.",
                f"All {total} goal facts are satisfied now.",
            )
        self.goal_literal_claims(k, k + 1, unsat)
        return self.pick(
            f"Goal progress: {len(sat)} of {total}; still needed: {_join(unsat)}.",
            f"{len(sat)}/{total} goal facts done; missing {_join(unsat)}.",
        )

    def step(self, k: int) -> str:
        head = self.pick(
            f"Step {k + 1}: {self.plan[k]}.",
            f"Step {k + 1} is {self.plan[k]}.",
            f"Step {k + 1}. Action: {self.plan[k]}.",
        )
        explored, _ = self.explore(k)
        return "\n".join(x for x in (head, self.why(k), self.check(k), explored, self.progress(k)) if x)

    def conclusion(self) -> str:
        n = len(self.plan)
        sat, unsat = self.goal_status(self.states[n])
        assert not unsat, "template CoT is only written for plans that reach the goal"
        self.goal_literal_claims(n - 1, n, sat)
        text = self.pick(
            f"After the last step the goal is met: {_join(sat)}.",
            f"Final check: {_join(sat)} {_be(sat, 'holds', 'all hold')}, so the goal is reached.",
        )
        if self.optimal and n:
            text += f" The plan has {n} steps, the fewest possible for this problem."
        return text


def template_cot(
    task: StripsTask,
    plan: list[str],
    rng: random.Random,
    optimal: bool = False,
    alternatives: int = 2,
    backtrack: float = 0.5,
) -> TemplateCot:
    """The template CoT of a valid plan that reaches the goal (ValueError otherwise).

    ``optimal`` adds the statement that no shorter plan exists; pass it only
    when an optimal planner proved it.
    """
    states = simulate(task, plan)
    if not task.is_goal(states[-1]):
        raise ValueError("the plan does not reach the goal")
    w = _Writer(task, plan, states, rng, optimal, alternatives, backtrack)
    sections = [w.intro(), *(w.step(k) for k in range(len(plan))), w.conclusion()]
    return TemplateCot(sections=sections, plan=list(plan), claims=w.claims)


def check_claims(task: StripsTask, plan: list[str], claims: list[Claim]) -> list[str]:
    """Every claim that the simulator contradicts (empty when the text is faithful)."""
    states = simulate(task, plan)
    problems = []
    for c in claims:
        state = states[c.state]
        if c.hypothetical is not None:
            alt = task.instantiate(*parse_atom(c.hypothetical))
            if not alt.applicable(state):
                problems.append(f"step {c.step + 1}: {c.hypothetical} is said to be possible but is not")
                continue
            state = alt.apply(state)
        if task.holds(state, parse_atom(c.atom)) != c.value:
            where = f"after {c.hypothetical}" if c.hypothetical else f"in state {c.state}"
            problems.append(
                f"step {c.step + 1}: {c.atom} is said to be {c.value} {where} ({c.kind}), but the simulator disagrees"
            )
    return problems
