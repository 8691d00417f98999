"""A compact grounded form of a parsed task, for the hot loops.

States are Python ints used as bit sets: bit i is set when atom i is true. An
action is applicable when ``state & pre == pre and not state & neg``; its
successor is ``(state & ~delete) | add`` (PDDL semantics: deletes first, then
adds, so an atom both deleted and added stays true). Validating thousands of
plans or running random walks this way is far faster than going through
unified-planning's expression trees; tests check it against unified-planning's
own validator.

Atoms are ``(predicate, args)`` tuples and get ids on first use, so atoms that
only a bad plan mentions (say, a static atom that is false) still get a bit.

Beyond STRIPS (see :meth:`StripsTask.adl_features`): a precondition or goal may
hold formulas (or, imply, forall, exists, nested not; grounded by
:mod:`pipeline.pddl.formula`), effects may be conditional (``when``, ``forall``),
actions may cost (``:action-costs``) and predicates may be derived (``:derived``,
evaluated to a stratified fixpoint after every step, as VAL does). Pure STRIPS
actions stay :class:`GroundAction`; the others are :class:`AdlGroundAction`, with
the same ``applicable`` / ``apply``.
"""

from __future__ import annotations

import itertools
import random
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from pipeline.errors import AtomError, SchemaError
from pipeline.pddl import formula as fml
from pipeline.pddl.atoms import ArgRef, Atom, Axiom, CondEffect, LiftedAtom, format_atom
from pipeline.pddl.formula import TRUE, Conj

if TYPE_CHECKING:
    from unified_planning.model import FNode, Problem


@dataclass(frozen=True)
class Schema:
    """An action schema: conjunctive literals, add and delete lists (STRIPS); formulas,
    conditional effects and a cost expression beyond it (empty / None for STRIPS)."""

    name: str
    params: tuple[str, ...]  # parameter names without '?'
    param_types: tuple[str, ...]
    pre_pos: tuple[LiftedAtom, ...]
    pre_neg: tuple[LiftedAtom, ...]
    equal: tuple[tuple[ArgRef, ArgRef], ...]
    not_equal: tuple[tuple[ArgRef, ArgRef], ...]
    add: tuple[LiftedAtom, ...]
    delete: tuple[LiftedAtom, ...]
    pre_formulas: tuple[tuple, ...] = ()  # precondition conjuncts that are not literals
    cond_effects: tuple[CondEffect, ...] = ()
    cost: tuple | None = None  # a numeric expression (see _numeric); None: every step costs 1

    @property
    def is_strips(self) -> bool:
        return not self.pre_formulas and not self.cond_effects


@dataclass(frozen=True)
class GroundAction:
    name: str
    args: tuple[str, ...]
    pre: int
    neg: int
    add: int
    delete: int
    # Equality constraints that failed for these arguments (such an action is never applicable).
    violated_equalities: tuple[str, ...] = ()
    # The step's cost (1 without :action-costs); None when it reads a function value :init does not give.
    cost: int | float | None = 1

    @property
    def text(self) -> str:
        return f"({self.name}{''.join(' ' + a for a in self.args)})"

    def applicable(self, state: int) -> bool:
        return not self.violated_equalities and state & self.pre == self.pre and not state & self.neg

    def apply(self, state: int) -> int:
        return (state & ~self.delete) | self.add


@dataclass(frozen=True)
class AdlGroundAction(GroundAction):
    """A ground action with a precondition formula, conditional effects or derived predicates to update.

    Conditions are tested on the state before the action; then every delete of the
    effects that fire, then every add (PDDL), then the axioms' fixpoint (``closure``).
    """

    formula: Conj = TRUE
    effects: tuple[tuple[Conj, int, int], ...] = ()  # (condition, add mask, delete mask)
    closure: object = None  # StripsTask.close, when the task has derived predicates

    def applicable(self, state: int) -> bool:
        return (
            not self.violated_equalities
            and state & self.pre == self.pre
            and not state & self.neg
            and self.formula.holds(state)
        )

    def apply(self, state: int) -> int:
        add, delete = self.add, self.delete
        for cond, a, d in self.effects:
            if cond.holds(state):
                add |= a
                delete |= d
        state = (state & ~delete) | add
        return state if self.closure is None else self.closure(state)


def _resolve(ref: ArgRef, binding: Sequence[str]) -> str:
    return binding[ref] if isinstance(ref, int) else ref


def _checks_by_last_param(s: Schema, static: set[str]) -> list[list]:
    """checks[k]: the static preconditions and (in)equalities of ``s`` whose last parameter is k, so that
    the grounder tests each as soon as it can (constant-only ones go first)."""

    def last_param(refs) -> int:
        return max((r for r in refs if isinstance(r, int)), default=0)

    checks: list[list] = [[] for _ in range(max(len(s.params), 1))]
    for a in s.pre_pos:
        if a.predicate in static:
            checks[last_param(a.args)].append(("pos", a))
    for a in s.pre_neg:
        if a.predicate in static:
            checks[last_param(a.args)].append(("neg", a))
    for pair in s.equal:
        checks[last_param(pair)].append(("eq", pair))
    for pair in s.not_equal:
        checks[last_param(pair)].append(("neq", pair))
    return checks


def _literals(node: FNode, params: dict[str, int], out: dict[str, list]) -> None:
    """Flatten a precondition into positive, negative and (in)equality literals; other conjuncts
    (or, imply, quantifiers, a negated formula) go to ``out["formulas"]`` as lifted formulas."""
    if node.is_and():
        for arg in node.args:
            _literals(arg, params, out)
    elif node.is_true():
        return
    elif node.is_fluent_exp():
        out["pos"].append(_lifted(node, params))
    elif node.is_not() and node.arg(0).is_fluent_exp():
        out["neg"].append(_lifted(node.arg(0), params))
    elif node.is_not() and node.arg(0).is_equals():
        out["neq"].append(tuple(_ref(a, params) for a in node.arg(0).args))
    elif node.is_equals():
        out["eq"].append(tuple(_ref(a, params) for a in node.args))
    else:
        out["formulas"].append(fml.from_up(node, params))


def _numeric(node: FNode, params: dict[str, int]) -> tuple:
    """A cost expression: ("num", v), ("fn", name, refs) for a function of the task's :init, or (op, a, b)."""
    if node.is_int_constant() or node.is_real_constant():
        v = node.constant_value()
        return ("num", int(v) if v == int(v) else float(v))
    if node.is_fluent_exp():
        return ("fn", node.fluent().name, tuple(_ref(a, params) for a in node.args))
    for test, op in (("is_plus", "+"), ("is_minus", "-"), ("is_times", "*"), ("is_div", "/")):
        if getattr(node, test)():
            out = _numeric(node.arg(0), params)
            for a in node.args[1:]:
                out = (op, out, _numeric(a, params))
            return out
    raise SchemaError(f"unsupported cost expression {node} (a number, a function of :init, + - * /)")


def _evaluate(expr: tuple, binding: Sequence[str], functions: dict[Atom, float]) -> int | float | None:
    kind = expr[0]
    if kind == "num":
        return expr[1]
    if kind == "fn":
        return functions.get((expr[1], tuple(_resolve(r, binding) for r in expr[2])))
    a, b = _evaluate(expr[1], binding, functions), _evaluate(expr[2], binding, functions)
    if a is None or b is None:
        return None
    if kind == "/":
        return a / b if b else None
    return a + b if kind == "+" else a - b if kind == "-" else a * b


def _ref(node: FNode, params: dict[str, int]) -> ArgRef:
    return fml._ref(node, params)  # parameters, quantified variables (slots after them) and objects


def _lifted(node: FNode, params: dict[str, int]) -> LiftedAtom:
    return LiftedAtom(node.fluent().name, tuple(_ref(a, params) for a in node.args))


TOTAL_COST = "total-cost"


def _effect_groups(action, params: dict[str, int]):
    """Effects grouped by (forall variables, condition): the unconditional ones first, as add/delete lists."""
    add, delete, cost, groups = [], [], None, {}
    for eff in action.effects:
        if eff.is_increase() and eff.fluent.is_fluent_exp() and eff.fluent.fluent().name == TOTAL_COST:
            # A domain read without a problem (no :metric): unified-planning leaves the cost as an effect.
            term = _numeric(eff.value, params)
            cost = term if cost is None else ("+", cost, term)
            continue
        if not eff.is_assignment() or not eff.value.is_bool_constant():
            raise SchemaError(f"unsupported effect {eff} (numeric effects other than total-cost need :numeric-fluents)")
        if not eff.is_conditional() and not eff.is_forall():
            (add if eff.value.is_true() else delete).append(_lifted(eff.fluent, params))
            continue
        variables = tuple((v.name, v.type.name) for v in eff.forall)
        key = (variables, eff.condition)
        groups.setdefault(key, ([], []))[0 if eff.value.is_true() else 1].append(eff)
    conds = []
    for (variables, condition), (adds, dels) in groups.items():
        scope = {**params, **{name: len(params) + i for i, (name, _) in enumerate(variables)}}
        conds.append(
            CondEffect(
                variables=variables,
                condition=fml.from_up(condition, scope),
                add=tuple(_lifted(e.fluent, scope) for e in adds),
                delete=tuple(_lifted(e.fluent, scope) for e in dels),
            )
        )
    return add, delete, tuple(conds), cost


def schema_from_up(action, cost: FNode | None = None) -> Schema:
    """The schema of an action; ``cost`` is its cost expression from the problem's :metric, if any."""
    params = {p.name: i for i, p in enumerate(action.parameters)}
    lits: dict[str, list] = {"pos": [], "neg": [], "eq": [], "neq": [], "formulas": []}
    for pre in action.preconditions:
        _literals(pre, params, lits)
    add, delete, cond_effects, effect_cost = _effect_groups(action, params)
    return Schema(
        name=action.name,
        params=tuple(p.name for p in action.parameters),
        param_types=tuple(p.type.name for p in action.parameters),
        pre_pos=tuple(lits["pos"]),
        pre_neg=tuple(lits["neg"]),
        equal=tuple(lits["eq"]),
        not_equal=tuple(lits["neq"]),
        add=tuple(add),
        delete=tuple(delete),
        pre_formulas=tuple(lits["formulas"]),
        cond_effects=cond_effects,
        cost=_numeric(cost, params) if cost is not None else effect_cost,
    )


def _action_costs(problem: Problem) -> dict[str, FNode] | None:
    """Cost expression per action name from a ``(:metric minimize (total-cost))``; None without one."""
    from unified_planning.model.metrics import MinimizeActionCosts

    for metric in problem.quality_metrics:
        if isinstance(metric, MinimizeActionCosts):
            env = problem.environment.expression_manager
            default = metric.default if metric.default is not None else env.Int(0)
            return {
                a.name: (metric.costs.get(a) if metric.costs.get(a) is not None else default) for a in problem.actions
            }
    return None


@dataclass
class StripsTask:
    """Grounded view of a task. Build with :meth:`from_up`."""

    schemas: dict[str, Schema]
    predicates: dict[str, int]  # name -> arity
    objects: dict[str, str]  # object (and constant) name -> its type
    type_ancestors: dict[str, tuple[str, ...]]  # type -> itself and every supertype
    init_atoms: frozenset[Atom]
    goal_pos: tuple[Atom, ...]
    goal_neg: tuple[Atom, ...]
    constants: frozenset[str] = frozenset()  # the domain's constants (not declared in problems)
    predicate_types: dict[str, tuple[str, ...]] = field(default_factory=dict)
    atoms: list[Atom] = field(default_factory=list)
    atom_ids: dict[Atom, int] = field(default_factory=dict)
    _grounded: list[GroundAction] | None = field(default=None, repr=False)
    _instances: dict[tuple[str, tuple[str, ...]], GroundAction] = field(default_factory=dict, repr=False)
    goal_formulas: tuple[tuple, ...] = ()  # goal conjuncts that are not literals (lifted, no parameters)
    axioms: tuple[Axiom, ...] = ()  # derived predicates
    functions: dict[Atom, int | float] = field(default_factory=dict)  # the :init's function values (costs)
    _adl: dict = field(default_factory=dict, repr=False)  # grounded goal formulas, axioms, static set

    # ---- construction -------------------------------------------------------------------
    @classmethod
    def from_up(cls, problem: Problem, constants: frozenset[str] = frozenset(), unit_costs: bool = False) -> StripsTask:
        """The grounded view of a parsed task; ``unit_costs`` ignores :action-costs (every step costs 1)."""
        from pipeline.pddl.derived import AXIOM_PREFIX, axiom_from_up

        ancestors: dict[str, tuple[str, ...]] = {"object": ("object",)}
        for t in problem.user_types:
            chain, cur = [], t
            while cur is not None:
                chain.append(cur.name)
                cur = cur.father
            chain.append("object")
            ancestors[t.name] = tuple(dict.fromkeys(chain))
        objects = {o.name: (o.type.name if o.type.is_user_type() else "object") for o in problem.all_objects}
        init, functions = set(), {}
        for f, v in problem.explicit_initial_values.items():
            atom = (f.fluent().name, tuple(a.object().name for a in f.args))
            if v.is_bool_constant():
                if v.is_true():
                    init.add(atom)
            elif v.is_int_constant() or v.is_real_constant():
                n = v.constant_value()
                functions[atom] = int(n) if n == int(n) else float(n)
        init = frozenset(init)
        goal: dict[str, list] = {"pos": [], "neg": [], "eq": [], "neq": [], "formulas": []}
        for g in problem.goals:
            _literals(g, {}, goal)
        if goal["eq"] or goal["neq"]:
            # Ground equality goals are constant; keep them out of the atom sets.
            bad = [g for g in goal["eq"] if g[0] != g[1]] + [g for g in goal["neq"] if g[0] == g[1]]
            if bad:
                goal["pos"].append(LiftedAtom("__false_equality__", ()))
        costs = None if unit_costs else _action_costs(problem)
        actions = [a for a in problem.actions if not a.name.startswith(AXIOM_PREFIX)]
        schemas = {}
        for a in actions:
            s = schema_from_up(a, costs.get(a.name) if costs else None)
            schemas[a.name] = replace(s, cost=None) if unit_costs else s
        booleans = [f for f in problem.fluents if f.type.is_bool_type()]
        task = cls(
            schemas=schemas,
            predicates={f.name: f.arity for f in booleans},
            predicate_types={f.name: tuple(p.type.name for p in f.signature) for f in booleans},
            objects=objects,
            type_ancestors=ancestors,
            init_atoms=init,
            goal_pos=tuple(a.bind(()) for a in goal["pos"]),
            goal_neg=tuple(a.bind(()) for a in goal["neg"]),
            constants=constants,
            goal_formulas=tuple(goal["formulas"]),
            axioms=tuple(axiom_from_up(a) for a in problem.actions if a.name.startswith(AXIOM_PREFIX)),
            functions=functions,
        )
        for atom in sorted(init):
            task.atom_id(atom)
        return task

    def instance(
        self,
        objects: dict[str, str],
        init: list[Atom],
        goal_pos: list[Atom],
        goal_neg: list[Atom] = (),
    ) -> StripsTask:
        """A new problem of this task's domain, built without parsing.

        ``objects`` maps problem objects to types; this task's constants are kept.
        Generated problems (thousands in a sampling run) take this path; a test
        checks it against parsing the written PDDL with unified-planning.
        """
        constants = {o: t for o, t in self.objects.items() if o in self.constants}
        all_objects = {**constants, **objects}
        for o, t in objects.items():
            if t not in self.type_ancestors:
                raise AtomError(f"object {o}: type {t} is not declared in the domain's :types")
        for what, atoms in (("init", init), ("goal", goal_pos), ("goal", goal_neg)):
            for atom in atoms:
                self._check_atom(what, atom, all_objects)
        task = StripsTask(
            schemas=self.schemas,
            predicates=self.predicates,
            objects=all_objects,
            type_ancestors=self.type_ancestors,
            init_atoms=frozenset(init),
            goal_pos=tuple(goal_pos),
            goal_neg=tuple(goal_neg),
            constants=self.constants,
            predicate_types=self.predicate_types,
            axioms=self.axioms,
        )
        for atom in sorted(task.init_atoms):
            task.atom_id(atom)
        return task

    def _check_atom(self, what: str, atom: Atom, objects: dict[str, str]) -> None:
        pred, args = atom
        arity = self.predicates.get(pred)
        if arity is None:
            raise AtomError(f"{what} atom {format_atom(atom)}: predicate {pred} is not declared in the domain")
        if arity != len(args):
            raise AtomError(
                f"{what} atom {format_atom(atom)}: predicate {pred} takes {arity} argument(s), got {len(args)}"
            )
        missing = [a for a in args if a not in objects]
        if missing:
            raise AtomError(f"{what} atom {format_atom(atom)}: object(s) {', '.join(missing)} not declared")

    # ---- atoms and states -----------------------------------------------------------------
    def atom_id(self, atom: Atom) -> int:
        i = self.atom_ids.get(atom)
        if i is None:
            i = len(self.atoms)
            self.atoms.append(atom)
            self.atom_ids[atom] = i
        return i

    def mask(self, atoms) -> int:
        m = 0
        ids = self.atom_ids
        for a in atoms:
            i = ids.get(a)
            m |= 1 << (self.atom_id(a) if i is None else i)
        return m

    @property
    def init(self) -> int:
        state = self.mask(self.init_atoms)
        return self.close(state) if self.axioms else state

    @property
    def goal_mask(self) -> tuple[int, int]:
        return self.mask(self.goal_pos), self.mask(self.goal_neg)

    def is_goal(self, state: int) -> bool:
        pos, neg = self.goal_mask
        return state & pos == pos and not state & neg and all(c.holds(state) for c, _ in self.goal_parts)

    # ---- beyond STRIPS --------------------------------------------------------------------
    def adl_features(self) -> list[str]:
        """What this task uses beyond STRIPS with negative preconditions and equality (empty for STRIPS).

        Consumers that read only a schema's literal lists (the CoT writer, the PDDL writer, action
        model learning) refuse a task for which this is not empty.
        """
        out = []
        if any(s.pre_formulas for s in self.schemas.values()):
            out.append("precondition formulas (or, imply, forall, exists)")
        if any(s.cond_effects for s in self.schemas.values()):
            out.append("conditional effects")
        if self.goal_formulas:
            out.append("goal formulas (or, imply, forall, exists)")
        if self.axioms:
            out.append("derived predicates")
        if any(s.cost is not None for s in self.schemas.values()):
            out.append("action costs")
        return out

    @property
    def has_costs(self) -> bool:
        """Whether some action has an :action-costs expression (else every step costs 1)."""
        has = self._adl.get("has_costs")
        if has is None:
            has = self._adl["has_costs"] = any(s.cost is not None for s in self.schemas.values())
        return has

    def plan_cost(self, steps) -> int | float:
        """The summed cost of steps (PlanStep or GroundAction: a name and args) known to be applicable."""
        return sum(self.instantiate(s.name, s.args).cost for s in steps)

    def _grounder(self) -> fml.Grounder:
        g = self._adl.get("grounder")
        if g is None:
            by_type: dict[str, list[str]] = {}

            def objects_of_type(t: str) -> list[str]:
                if t not in by_type:
                    by_type[t] = self.objects_of_type(t)
                return by_type[t]

            g = self._adl["grounder"] = fml.Grounder(
                objects_of_type, self._static_predicates(), self.init_atoms, self.atom_id
            )
        return g

    @property
    def goal_parts(self) -> list[tuple[Conj, str]]:
        """The goal's formula conjuncts, grounded, each with its PDDL text (empty for a conjunctive goal)."""
        parts = self._adl.get("goal")
        if parts is None:
            g = self._grounder() if self.goal_formulas else None
            parts = self._adl["goal"] = [(g.ground(f, ()), fml.format_formula(f, ())) for f in self.goal_formulas]
        return parts

    def close(self, state: int) -> int:
        """The state with its derived atoms recomputed: each stratum's axioms to a fixpoint, lowest first."""
        from pipeline.pddl.derived import ground_axioms

        ground = self._adl.get("axioms")
        if ground is None:
            ground = self._adl["axioms"] = ground_axioms(self)
        derived_mask, strata = ground
        state &= ~derived_mask
        for rules in strata:
            pending = rules
            while pending:
                left = []
                for body, bit in pending:
                    if body.holds(state):
                        state |= bit
                    elif not state & bit:
                        left.append((body, bit))
                if len(left) == len(pending):
                    break
                pending = left
        return state

    def state_atoms(self, state: int) -> list[Atom]:
        out = []
        while state:
            low = state & -state  # lowest set bit
            out.append(self.atoms[low.bit_length() - 1])
            state ^= low
        return sorted(out)

    def state_strings(self, state: int) -> list[str]:
        return [format_atom(a) for a in self.state_atoms(state)]

    def holds(self, state: int, atom: Atom) -> bool:
        i = self.atom_ids.get(atom)
        return i is not None and bool(state >> i & 1)

    # ---- typing ---------------------------------------------------------------------------
    def is_of_type(self, obj: str, type_name: str) -> bool:
        t = self.objects.get(obj)
        return t is not None and type_name in self.type_ancestors.get(t, (t, "object"))

    def objects_of_type(self, type_name: str) -> list[str]:
        return sorted(o for o in self.objects if self.is_of_type(o, type_name))

    # ---- actions --------------------------------------------------------------------------
    def instantiate(self, name: str, args: Sequence[str]) -> GroundAction:
        """The ground action for a schema and arguments. Arity and object names must be checked first."""
        key = (name, tuple(args))
        inst = self._instances.get(key)
        if inst is not None:
            return inst
        s = self.schemas[name]
        binding = tuple(args)
        violated = tuple(
            f"(= {_resolve(a, binding)} {_resolve(b, binding)})"
            for a, b in s.equal
            if _resolve(a, binding) != _resolve(b, binding)
        ) + tuple(
            f"(not (= {_resolve(a, binding)} {_resolve(b, binding)}))"
            for a, b in s.not_equal
            if _resolve(a, binding) == _resolve(b, binding)
        )
        common = dict(
            name=name,
            args=binding,
            pre=self.mask([a.bind(binding) for a in s.pre_pos]),
            neg=self.mask([a.bind(binding) for a in s.pre_neg]),
            add=self.mask([a.bind(binding) for a in s.add]),
            delete=self.mask([a.bind(binding) for a in s.delete]),
            violated_equalities=violated,
            # An action with no cost effect costs 0 in a task with costs (settlers' saw-wood, as VAL and Fast
            # Downward count it), 1 in a task without.
            cost=(0 if self.has_costs else 1) if s.cost is None else _evaluate(s.cost, binding, self.functions),
        )
        if common["cost"] is None:  # a cost :init does not define: VAL cannot apply the step, nor can we
            inst = AdlGroundAction(**common, formula=fml.FALSE)
        elif s.is_strips and not self.axioms:
            inst = GroundAction(**common)
        else:
            inst = self._adl_action(s, binding, common)
        self._instances[key] = inst
        return inst

    def _adl_action(self, s: Schema, binding: tuple[str, ...], common: dict) -> AdlGroundAction:
        g = self._grounder()
        formula = fml.conj([g.ground(f, binding) for f in s.pre_formulas])
        add, delete, effects = common["add"], common["delete"], []
        for ce in s.cond_effects:
            domains = [g.objects_of_type(t) for _, t in ce.variables]
            for objs in itertools.product(*domains):
                full = (*binding, *objs)
                cond = g.ground(ce.condition, full)
                if cond is fml.FALSE:
                    continue
                a = self.mask([la.bind(full) for la in ce.add])
                d = self.mask([la.bind(full) for la in ce.delete])
                if cond is TRUE:
                    add, delete = add | a, delete | d
                else:
                    effects.append((cond, a, d))
        common = {**common, "add": add, "delete": delete}
        return AdlGroundAction(
            **common, formula=formula, effects=tuple(effects), closure=self.close if self.axioms else None
        )

    def unmet_preconditions(self, action: GroundAction, state: int) -> list[str]:
        """Precondition literals (and formula conjuncts) of ``action`` that are false in ``state``, as PDDL."""
        s = self.schemas[action.name]
        unmet = list(action.violated_equalities)
        for la in s.pre_pos:
            atom = la.bind(action.args)
            if not self.holds(state, atom):
                unmet.append(format_atom(atom))
        for la in s.pre_neg:
            atom = la.bind(action.args)
            if self.holds(state, atom):
                unmet.append(f"(not {format_atom(atom)})")
        if s.pre_formulas:
            g = self._grounder()
            for f in s.pre_formulas:
                if not g.ground(f, action.args).holds(state):
                    unmet.append(fml.format_formula(f, action.args))
        return unmet

    def _static_predicates(self) -> set[str]:
        changed = {la.predicate for s in self.schemas.values() for la in s.add + s.delete}
        changed |= {la.predicate for s in self.schemas.values() for ce in s.cond_effects for la in ce.add + ce.delete}
        changed |= {ax.head.predicate for ax in self.axioms}
        return set(self.predicates) - changed

    def _bindings(self, s: Schema, static: set[str]) -> Iterator[tuple[str, ...]]:
        """Parameter bindings that satisfy the static preconditions and (in)equalities.

        Backtracking binds one parameter at a time and checks each constraint as
        soon as all its parameters are bound, so the cross product is never built.
        """
        n = len(s.params)
        domains = [self.objects_of_type(t) for t in s.param_types]
        init = self.init_atoms
        checks = _checks_by_last_param(s, static)

        def ok(kind, item, binding) -> bool:
            if kind == "pos":
                return item.bind(binding) in init
            if kind == "neg":
                return item.bind(binding) not in init
            a, b = (_resolve(r, binding) for r in item)
            return (a == b) if kind == "eq" else (a != b)

        if n == 0:
            if all(ok(kind, item, ()) for kind, item in checks[0]):
                yield ()
            return
        binding: list[str] = [""] * n

        def extend(k: int):
            for obj in domains[k]:
                binding[k] = obj
                if all(ok(kind, item, binding) for kind, item in checks[k]):
                    if k + 1 == n:
                        yield tuple(binding)
                    else:
                        yield from extend(k + 1)

        yield from extend(0)

    def ground_actions(self) -> list[GroundAction]:
        """Every ground action whose static preconditions hold (computed once)."""
        if self._grounded is None:
            static = self._static_predicates()
            out = []
            for s in self.schemas.values():
                for binding in self._bindings(s, static):
                    out.append(self.instantiate(s.name, binding))
            self._grounded = out
        return self._grounded

    def applicable(self, state: int) -> list[GroundAction]:
        return [a for a in self.ground_actions() if a.applicable(state)]

    def random_walk(self, state: int, steps: int, rng: random.Random) -> tuple[list[GroundAction], list[int]]:
        """A walk of up to ``steps`` random applicable actions; stops early at a dead end."""
        actions, states = [], [state]
        for _ in range(steps):
            choices = self.applicable(state)
            if not choices:
                break
            a = rng.choice(choices)
            state = a.apply(state)
            actions.append(a)
            states.append(state)
        return actions, states


_ATOM = re.compile(r"^\(\s*([^()\s]+)((?:\s+[^()\s]+)*)\s*\)$")
_NEGATED = re.compile(r"^\(\s*not\s+(\(.*\))\s*\)$", re.IGNORECASE | re.DOTALL)


def parse_atom(text: str) -> Atom:
    """'(on a b)' -> ('on', ('a', 'b')): the inverse of format_atom (lenient: for text this code wrote)."""
    parts = text.strip().strip("()").split()
    return parts[0].lower(), tuple(p.lower() for p in parts[1:])


def parse_literal(text: str) -> tuple[bool, Atom]:
    """'(on a b)' -> (True, atom); '(not (on a b))' -> (False, atom).

    Strict, unlike parse_atom: literals come from problems.jsonl, which people edit.
    """
    t = text.strip() if isinstance(text, str) else ""
    m = _NEGATED.match(t)
    positive, atom = (False, m.group(1)) if m else (True, t)
    if not _ATOM.match(atom):
        raise AtomError(f"expected a literal '(predicate arg ...)' or '(not (predicate arg ...))', got {text!r}")
    return positive, parse_atom(atom)
