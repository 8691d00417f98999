"""Safe action-model learning (SAM, Stern & Juba 2017; lifted form after Juba, Le & Stern 2021).

Given a domain's *signature* (types, constants, typed predicates, actions with
typed parameters) and fully observed demonstrations (states and the ground
actions between them), :func:`learn_model` writes a STRIPS domain that admits
only plans that are valid in the domain which produced the demonstrations.
No LLM is involved.

Candidate lifted atoms
    For an action, every atom of a signature predicate whose arguments are the
    action's parameters or the domain's constants, type-legally (the argument's
    type is a subtype of the predicate's parameter type, which is what
    unified-planning demands of any domain, the true one included). A lifted
    atom is *evaluated* on an observation by grounding it with the
    observation's arguments; atoms are never lifted back from ground atoms, so
    an observation whose arguments repeat an object, or bind a parameter to a
    constant, is handled soundly instead of being skipped (see below).

Two regimes, chosen by whether the true domain may use negative preconditions
(``Signature.negative_preconditions``, or ``exact=`` to force one):

*Positive regime* (STRIPS domains; the output has positive preconditions only).
    The learned model keeps the invariant "learned state ⊆ true state", which
    with positive preconditions and positive goals is all safety needs:

    - preconditions: the candidate atoms true before *every* observed use (a
      superset of the true preconditions, for any argument bindings);
    - add effects: only *certain* ones. An atom that became true in an
      observation must be added by one of its liftings (the candidates that
      ground to it with that observation's arguments) that is true after in
      every observation; when exactly one lifting qualifies it is a true add
      effect. Ambiguous ones are left out (a missing add only makes the learned
      state smaller);
    - delete effects: every candidate that is not ruled out as a delete. An
      observation rules a candidate out when its grounding is true afterwards
      and no *other* lifting of that ground atom could have re-added it. This
      over-approximates the true deletes (extra deletes only make the learned
      state smaller), so atoms false before and after every use (say
      ``(on ?x ?x)``) appear as harmless deletes.
    - one assumption, for atoms with several liftings only. A ground atom
      has several liftings when an observation repeats an object or binds a
      parameter to a constant: bw_align's ``(rotate b1 north east)`` grounds
      both ``(quarter-turn ?from ?to)`` and ``(quarter-turn north east)`` to
      one atom. "True afterwards" rules a lifting out as a delete only if no
      other lifting could have re-added the atom, and an always-true constant
      atom always could; then rotate would have to delete its own static
      precondition. So a lifting that mentions a constant, of a predicate that
      no observed transition ever changes, is assumed not to be an add effect
      (it re-adds nothing). Repeated objects without constants need no
      assumption, and under the usual injective-binding assumption (no repeats,
      no constants bound) every atom has one lifting and this is never used.
    - equality: when the signature allows ``:equality``, ``(= a b)`` and
      ``(not (= a b))`` over parameters and constants that held in every
      observation are kept as preconditions (the true model's equality
      constraints are among them).

    So repeated arguments and parameters bound to constants are not skipped:
    every observation is used (the proof of safety holds for any bindings, in
    the demonstrations and in later plans alike). The argument needs positive
    goals: a problem with a negative goal wants the exact regime (``exact=True``).

*Exact regime* (the true domain may use negative preconditions; the output
    uses ``:negative-preconditions`` and ``:equality``). With negation the
    learned state must equal the true state, which is classic SAM under the
    injective-binding assumption:

    - only *clean* observations are used: arguments pairwise distinct and none
      bound to a domain constant, so each ground atom has a single lifting;
      the others are skipped (counted in ``LearnedModel.skipped``);
    - the learned action forbids unclean bindings: ``(not (= ?p ?q))`` for
      every two parameters whose types overlap and ``(not (= ?p c))`` for every
      constant ``c`` a parameter could take (so an action that was only seen
      with constants, or with repeated arguments, is dropped or restricted:
      safe, less complete);
    - preconditions: atoms true before every clean use, and ``(not a)`` for atoms
      false before every clean use;
    - add effects: atoms seen false before and true after; delete effects:
      atoms seen true before and false after.

Actions never observed (cleanly, in the exact regime) are left out.

Demonstrations (``demos.jsonl``, one trajectory per line)::

    {"problem_file": "path or null", "objects": {"b1": "block", ...},
     "states": [["(on b1 b2)", ...], ...], "actions": ["(unstack b1 b2)", ...]}

with ``len(states) == len(actions) + 1``; states list every true atom (full
observability, static atoms included); ``objects`` excludes the domain's
constants (the learner itself needs only states and actions: types come from
the signature). Extra keys are kept in ``Demo.meta`` and written back
(``make_demos`` adds ``family``, ``problem`` (the PDDL text) and ``planner``).
Atoms of predicates outside the signature are ignored; demonstrations that no
STRIPS model with the signature could produce raise InconsistentDemosError.
"""

from __future__ import annotations

import itertools
import json
import random
import re
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from pipeline.errors import InconsistentDemosError, InputFileError, PipelineError
from pipeline.pddl.ground import Atom, LiftedAtom, StripsTask, format_atom, parse_atom

if TYPE_CHECKING:
    from pipeline.pddl import PlanningTask

Param = tuple[str, str]  # (name without '?', type)
GroundStep = tuple[str, tuple[str, ...]]  # (action name, args)


# ---- signature -----------------------------------------------------------------------------


@dataclass
class Signature:
    """What the learner is told about a domain: names and types, no preconditions or effects.

    ``types`` maps every type to its parent (``object`` is the root and maps to
    None); ``predicates`` and ``actions`` map names to their typed parameters.
    ``negative_preconditions`` / ``equality``: the true domain may use them
    (its :requirements declare them, or its actions use them).
    """

    name: str
    types: dict[str, str | None]
    constants: dict[str, str]
    predicates: dict[str, tuple[Param, ...]]
    actions: dict[str, tuple[Param, ...]]
    negative_preconditions: bool = False
    equality: bool = False

    def __post_init__(self):
        self.types = {"object": None, **{t: p for t, p in self.types.items() if t != "object"}}

    # -- types
    def ancestors(self, t: str) -> tuple[str, ...]:
        chain, cur = [], t
        while cur is not None and cur not in chain:
            chain.append(cur)
            cur = self.types.get(cur, "object" if cur != "object" else None)
        if "object" not in chain:
            chain.append("object")
        return tuple(chain)

    def is_subtype(self, t: str, of: str) -> bool:
        return of in self.ancestors(t)

    def overlap(self, a: str, b: str) -> bool:
        """Objects of type a and of type b can be the same object (one type is under the other)."""
        return self.is_subtype(a, b) or self.is_subtype(b, a)

    @property
    def typed(self) -> bool:
        return len(self.types) > 1

    # -- construction
    @classmethod
    def from_strips(
        cls,
        strips: StripsTask,
        name: str = "learned",
        predicate_types: dict[str, Sequence[str]] | None = None,
        negative_preconditions: bool | None = None,
        equality: bool | None = None,
    ) -> Signature:
        """A signature from a grounded reference task.

        A ``StripsTask`` keeps predicate arities, not their parameter types:
        pass ``predicate_types`` when known (``from_domain`` does), otherwise
        each position gets the least common supertype of every use in the
        schemas, the initial state and the goal. Flags default to what the
        schemas use.
        """
        types: dict[str, str | None] = {}
        for t, chain in strips.type_ancestors.items():
            types[t] = chain[1] if len(chain) > 1 else (None if t == "object" else "object")
        constants = {c: strips.objects[c] for c in sorted(strips.constants) if c in strips.objects}
        actions = {s.name: tuple(zip(s.params, s.param_types, strict=False)) for s in strips.schemas.values()}
        preds: dict[str, tuple[Param, ...]] = {}
        uses = _predicate_uses(strips)
        for p, arity in strips.predicates.items():
            if predicate_types and p in predicate_types:
                ptypes = tuple(predicate_types[p])
            else:
                ptypes = tuple(_lub(strips.type_ancestors, uses.get((p, i), set())) for i in range(arity))
            preds[p] = tuple((f"a{i + 1}", t) for i, t in enumerate(ptypes))
        schemas = strips.schemas.values()
        neg = any(s.pre_neg for s in schemas) if negative_preconditions is None else negative_preconditions
        eq = any(s.equal or s.not_equal for s in schemas) if equality is None else equality
        return cls(name, types, constants, preds, actions, neg, eq)

    @classmethod
    def from_domain(cls, domain_text: str, domain_file: str = "domain.pddl") -> Signature:
        """The signature of a PDDL domain (parsed with unified-planning; predicate types exact).

        The flags are set when the domain declares the requirement or uses it.
        """
        from pipeline.pddl.parse import declared_requirements, parse_domain, strip_comments

        problem = parse_domain(domain_text, domain_file)
        strips = StripsTask.from_up(problem, frozenset(o.name for o in problem.all_objects))
        reqs = {r for r, _, _ in declared_requirements(domain_text, domain_file)}
        m = re.search(r"\(\s*domain\s+([^\s()]+)", strip_comments(domain_text), re.IGNORECASE)
        sig = cls.from_strips(
            strips,
            name=m.group(1).lower() if m else "learned",
            predicate_types={f.name: [_type_name(p.type) for p in f.signature] for f in problem.fluents},
        )
        sig.negative_preconditions |= ":negative-preconditions" in reqs
        sig.equality |= ":equality" in reqs
        # Parameter names as written (unified-planning keeps them, without '?').
        sig.predicates = {f.name: tuple((p.name, _type_name(p.type)) for p in f.signature) for f in problem.fluents}
        return sig

    # -- JSON
    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "types": self.types,
            "constants": self.constants,
            "predicates": {k: [list(p) for p in v] for k, v in self.predicates.items()},
            "actions": {k: [list(p) for p in v] for k, v in self.actions.items()},
            "negative_preconditions": self.negative_preconditions,
            "equality": self.equality,
        }

    @classmethod
    def from_dict(cls, d: dict) -> Signature:
        return cls(
            name=d["name"],
            types=dict(d["types"]),
            constants=dict(d.get("constants", {})),
            predicates={k: tuple((a, t) for a, t in v) for k, v in d["predicates"].items()},
            actions={k: tuple((a, t) for a, t in v) for k, v in d["actions"].items()},
            negative_preconditions=bool(d.get("negative_preconditions", False)),
            equality=bool(d.get("equality", False)),
        )


def _type_name(t) -> str:
    return t.name if t.is_user_type() else "object"


def _predicate_uses(strips: StripsTask) -> dict[tuple[str, int], set[str]]:
    """(predicate, position) -> the types of what fills it in schemas, initial state and goal."""
    uses: dict[tuple[str, int], set[str]] = {}
    for s in strips.schemas.values():
        for la in (*s.pre_pos, *s.pre_neg, *s.add, *s.delete):
            for i, ref in enumerate(la.args):
                t = s.param_types[ref] if isinstance(ref, int) else strips.objects.get(ref, "object")
                uses.setdefault((la.predicate, i), set()).add(t)
    for pred, args in (*strips.init_atoms, *strips.goal_pos, *strips.goal_neg):
        for i, a in enumerate(args):
            uses.setdefault((pred, i), set()).add(strips.objects.get(a, "object"))
    return uses


def _lub(ancestors: dict[str, tuple[str, ...]], types: set[str]) -> str:
    """The most specific type that is a supertype of all of ``types`` (``object`` if none)."""
    if not types:
        return "object"
    chains = [ancestors.get(t, (t, "object")) for t in sorted(types)]
    common = set(chains[0]).intersection(*map(set, chains[1:]))
    for t in chains[0]:  # most specific first
        if t in common:
            return t
    return "object"


# ---- demonstrations ------------------------------------------------------------------------


@dataclass
class Demo:
    """One trajectory: states[i] --actions[i]--> states[i+1]."""

    objects: dict[str, str]
    states: list[frozenset[Atom]]
    actions: list[GroundStep]
    problem_file: str | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        if len(self.states) != len(self.actions) + 1:
            raise ValueError(
                f"a demo needs len(states) == len(actions) + 1, got {len(self.states)} and {len(self.actions)}"
            )

    def transitions(self) -> Iterable[tuple[frozenset[Atom], GroundStep, frozenset[Atom]]]:
        for i, a in enumerate(self.actions):
            yield self.states[i], a, self.states[i + 1]

    def to_json(self) -> dict:
        return {
            "problem_file": self.problem_file,
            "objects": dict(self.objects),
            "states": [sorted(format_atom(a) for a in s) for s in self.states],
            "actions": [format_atom(a) for a in self.actions],
            **self.meta,
        }

    @classmethod
    def from_json(cls, d: dict) -> Demo:
        if not isinstance(d, dict):
            raise TypeError("expected a JSON object with objects, states and actions")
        missing = [k for k in ("states", "actions") if k not in d]
        if missing:
            raise ValueError(f"missing key(s) {', '.join(missing)}")
        states, actions = d["states"], d["actions"]
        if not isinstance(states, list) or not all(isinstance(s, list) for s in states):
            raise ValueError("'states' must be a list of lists of atom strings such as \"(on a b)\"")
        if not isinstance(actions, list) or not all(isinstance(a, str) for a in actions):
            raise ValueError("'actions' must be a list of action strings such as \"(stack a b)\"")
        objects = d.get("objects") or {}
        if not isinstance(objects, dict):
            raise TypeError("'objects' must map object names to types")
        meta = {k: v for k, v in d.items() if k not in ("problem_file", "objects", "states", "actions")}
        return cls(
            objects={str(o).lower(): str(t).lower() for o, t in objects.items()},
            states=[frozenset(parse_atom(a) for a in s) for s in states],
            actions=[parse_atom(a) for a in actions],
            problem_file=d.get("problem_file"),
            meta=meta,
        )


def _as_demo(d: Demo | dict) -> Demo:
    return d if isinstance(d, Demo) else Demo.from_json(d)


def read_demos(path: str | Path) -> list[Demo]:
    """Read ``demos.jsonl``; a malformed line raises InputFileError naming file and line."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such file") from None
    demos = []
    for lineno, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            demos.append(Demo.from_json(json.loads(line)))
        except json.JSONDecodeError:
            raise InputFileError(f"{path}:{lineno}: expected one JSON object a line") from None
        except (TypeError, ValueError) as exc:
            raise InputFileError(f"{path}:{lineno}: {exc}") from None
    return demos


def write_demos(path: str | Path, demos: Iterable[Demo | dict]) -> None:
    from pipeline.io import atomic_write_jsonl

    atomic_write_jsonl(path, [_as_demo(d).to_json() for d in demos])


# ---- learning ------------------------------------------------------------------------------


@dataclass
class LearnedAction:
    name: str
    params: tuple[Param, ...]
    pre_pos: list[LiftedAtom]
    pre_neg: list[LiftedAtom]
    equal: list[tuple[int, int | str]]
    not_equal: list[tuple[int, int | str]]
    add: list[LiftedAtom]
    delete: list[LiftedAtom]
    observations: int  # transitions used


@dataclass
class LearnedModel:
    signature: Signature
    actions: dict[str, LearnedAction]
    exact: bool
    observed: dict[str, int]  # action -> transitions seen
    skipped: dict[str, int]  # action -> transitions not used (exact regime: unclean bindings)
    static: frozenset[str] = frozenset()  # predicates no observed transition changed

    def to_pddl(self) -> str:
        return write_domain(self.signature, list(self.actions.values()), self.exact)


def candidate_atoms(sig: Signature, params: Sequence[Param]) -> list[LiftedAtom]:
    """Every type-legal lifted atom over the action's parameters and the domain's constants."""
    out = []
    for pred, pparams in sig.predicates.items():
        choices = []
        for _, ptype in pparams:
            refs: list[int | str] = [i for i, (_, t) in enumerate(params) if sig.is_subtype(t, ptype)]
            refs += [c for c, ct in sorted(sig.constants.items()) if sig.is_subtype(ct, ptype)]
            choices.append(refs)
        for combo in itertools.product(*choices):
            out.append(LiftedAtom(pred, tuple(combo)))
    return out


def _ref_pairs(sig: Signature, params: Sequence[Param]) -> list[tuple[int, int | str]]:
    """Parameter pairs, and parameter/constant pairs, that could name the same object."""
    pairs: list[tuple[int, int | str]] = []
    for i, j in itertools.combinations(range(len(params)), 2):
        if sig.overlap(params[i][1], params[j][1]):
            pairs.append((i, j))
    for i, (_, t) in enumerate(params):
        for c, ct in sorted(sig.constants.items()):
            if sig.is_subtype(ct, t):
                pairs.append((i, c))
    return pairs


def _resolve(ref: int | str, args: Sequence[str]) -> str:
    return args[ref] if isinstance(ref, int) else ref


def _is_clean(args: Sequence[str], constants: dict[str, str]) -> bool:
    return len(set(args)) == len(args) and not any(a in constants for a in args)


def _learn_positive(sig: Signature, name: str, params, obs, static: frozenset[str] = frozenset()) -> LearnedAction:
    cands = candidate_atoms(sig, params)
    # Per observation: each candidate's grounding, and truth before and after.
    grounded = [[la.bind(args) for la in cands] for _, args, _ in obs]
    pre = set(range(len(cands)))
    possible_add = set(range(len(cands)))
    for (s, _, t), g in zip(obs, grounded, strict=False):
        pre -= {k for k in pre if g[k] not in s}
        possible_add -= {k for k in possible_add if g[k] not in t}
    certain_add, not_deleted = _certain_adds(name, cands, obs, grounded, possible_add, static)
    delete = set(range(len(cands))) - not_deleted - certain_add
    equal, not_equal = _observed_equalities(sig, params, obs) if sig.equality else ([], [])

    def pick(ks):
        return _sorted_atoms(cands[k] for k in ks)

    return LearnedAction(
        name, tuple(params), pick(pre), [], equal, not_equal, pick(certain_add), pick(delete), len(obs)
    )


def _certain_adds(name: str, cands, obs, grounded, possible_add: set[int], static: frozenset[str]):
    """(certain_add, not_deleted): the candidates that must be add effects, since they alone explain an atom
    that became true, and those that cannot be delete effects, since the atom is true after the action and
    no other lifting could have re-added it."""
    certain_add: set[int] = set()
    not_deleted: set[int] = set()
    for (s, args, t), g in zip(obs, grounded, strict=False):
        liftings: dict[Atom, list[int]] = {}
        for k, atom in enumerate(g):
            liftings.setdefault(atom, []).append(k)
        for atom, ks in liftings.items():
            adders = [k for k in ks if k in possible_add]
            if atom in t and atom not in s:
                if not adders:
                    raise InconsistentDemosError(
                        f"action {name}: {format_atom(atom)} became true in ({name} {' '.join(args)}), "
                        "but no lifting of it is true after every use of the action"
                    )
                if len(adders) == 1:
                    certain_add.add(adders[0])
            if atom in t:
                # Liftings that could have re-added the atom; the assumption of the module
                # docstring leaves out those that mention a constant, in a predicate that no
                # observed transition changed.
                if atom[0] in static:
                    adders = [k for k in adders if not any(isinstance(r, str) for r in cands[k].args)]
                for k in ks:
                    if not any(k2 != k for k2 in adders):
                        not_deleted.add(k)
    return certain_add, not_deleted


def _observed_equalities(sig: Signature, params, obs) -> tuple[list, list]:
    """(equal, not_equal): the reference pairs that named the same object in every observation, and those
    that never did."""
    equal, not_equal = [], []
    for a, b in _ref_pairs(sig, params):
        same = [_resolve(a, args) == _resolve(b, args) for _, args, _ in obs]
        if all(same):
            equal.append((a, b))
        elif not any(same):
            not_equal.append((a, b))
    return equal, not_equal


def _learn_exact(sig: Signature, name: str, params, obs, static: frozenset[str] = frozenset()) -> LearnedAction:
    cands = candidate_atoms(sig, params)
    pre_pos, pre_neg = set(range(len(cands))), set(range(len(cands)))
    add, delete, kept_false, kept_true = set(), set(), set(), set()
    for s, args, t in obs:
        for k, la in enumerate(cands):
            atom = la.bind(args)
            before, after = atom in s, atom in t
            (pre_neg if before else pre_pos).discard(k)
            {(False, True): add, (True, False): delete, (False, False): kept_false, (True, True): kept_true}[
                (before, after)
            ].add(k)
    for k in (add & kept_false) | (delete & kept_true) | (add & delete):
        raise InconsistentDemosError(
            f"action {name}: {format_atom(cands[k].bind(tuple('?' + p for p, _ in params)))} "
            "is an effect in one observation and not in another"
        )

    def pick(ks):
        return _sorted_atoms(cands[k] for k in ks)

    return LearnedAction(
        name,
        tuple(params),
        pick(pre_pos),
        pick(pre_neg),
        [],
        _ref_pairs(sig, params),
        pick(add),
        pick(delete),
        len(obs),
    )


def _sorted_atoms(atoms: Iterable[LiftedAtom]) -> list[LiftedAtom]:
    return sorted(atoms, key=lambda la: (la.predicate, [(isinstance(a, str), str(a)) for a in la.args]))


def learn_model(signature: Signature, demos: Iterable[Demo | dict], exact: bool | None = None) -> LearnedModel:
    """SAM over the demonstrations' transitions; ``exact`` defaults to ``signature.negative_preconditions``."""
    sig = signature
    exact = sig.negative_preconditions if exact is None else exact
    by_action: dict[str, list] = {}
    skipped: dict[str, int] = {}
    observed: dict[str, int] = {}
    changed: set[str] = set()
    for demo in map(_as_demo, demos):
        for s, (name, args), t in demo.transitions():
            changed.update(atom[0] for atom in s ^ t)
            if name not in sig.actions:
                raise InconsistentDemosError(f"demo action ({name} {' '.join(args)}): not an action of the signature")
            if len(args) != len(sig.actions[name]):
                raise InconsistentDemosError(
                    f"demo action ({name} {' '.join(args)}): takes {len(sig.actions[name])} argument(s)"
                )
            observed[name] = observed.get(name, 0) + 1
            if exact and not _is_clean(args, sig.constants):
                skipped[name] = skipped.get(name, 0) + 1
                continue
            by_action.setdefault(name, []).append((s, tuple(args), t))
    static = frozenset(sig.predicates) - changed
    learn = _learn_exact if exact else _learn_positive
    actions = {name: learn(sig, name, sig.actions[name], obs, static) for name, obs in sorted(by_action.items())}
    return LearnedModel(sig, actions, exact, observed, skipped, static)


def learn_from_demos(signature: Signature, demos: Iterable[Demo | dict], exact: bool | None = None) -> str:
    """The learned domain as PDDL text (see the module docstring for what is learned and why it is safe)."""
    return learn_model(signature, demos, exact).to_pddl()


# ---- writing -------------------------------------------------------------------------------


def write_domain(sig: Signature, actions: Sequence[LearnedAction], exact: bool = False) -> str:
    from pipeline.pddl.write import ActionText
    from pipeline.pddl.write import write_domain as write_pddl

    texts = []
    for a in actions:
        names = tuple(p for p, _ in a.params)

        def ref(r, names=names) -> str:
            return "?" + names[r] if isinstance(r, int) else r

        def atom(la: LiftedAtom, ref=ref) -> str:
            return f"({la.predicate}{''.join(' ' + ref(x) for x in la.args)})"

        pre = [atom(la) for la in a.pre_pos] + [f"(not {atom(la)})" for la in a.pre_neg]
        pre += [f"(= {ref(x)} {ref(y)})" for x, y in a.equal]
        pre += [f"(not (= {ref(x)} {ref(y)}))" for x, y in a.not_equal]
        eff = [atom(la) for la in a.add] + [f"(not {atom(la)})" for la in a.delete]
        texts.append(ActionText(a.name, list(a.params), pre, eff))
    types = {t: parent or "object" for t, parent in sig.types.items() if t != "object"} if sig.typed else {}
    comment = f"Learned by SAM (pipeline.learn.sam) from demonstrations; {'exact' if exact else 'positive'} regime."
    return write_pddl(
        sig.name, types, dict(sig.constants), {p: list(ps) for p, ps in sig.predicates.items()}, texts, comment=comment
    )


# ---- demonstrations from a family ------------------------------------------------------------


# The generic sampler's walks for families without a generator (conf/sample/default.yaml's sample.generic).
WALK = {"max_walk": 400, "pre_walk": 30}


def family_tasks(
    family: str, seed: int = 0, sizes: tuple[int, int] | None = None, max_draws: int = 1000, walk: dict | None = None
) -> Iterator[PlanningTask]:
    """Problems of a family as parsed tasks, from ``pipeline.sampling.draws.make_draft``.

    The family's generator, or random walks from an example problem for
    folders without one (``walk``: ``max_walk`` and ``pre_walk``, as in
    ``sample.generic``); ``sizes`` (inclusive) overrides ``family.yaml``'s size
    range (the generic walk's size is its number of goal atoms). Drafts that
    do not parse or whose goal already holds are skipped; at most
    ``max_draws`` drafts are tried. Deterministic in ``seed``.
    """
    from pipeline.families import load_family
    from pipeline.sampling.draws import DraftSpec, make_draft

    walk = walk or WALK
    fam = load_family(family)
    domain_file = str(fam.domain_file)
    domain_text = fam.domain_file.read_text(encoding="utf-8")
    if sizes is None:
        sizes = fam.size_range((1, 3))
    rng = random.Random(f"demos/{seed}/{fam.name}")
    for index in range(max_draws):
        spec = DraftSpec(
            family,
            domain_file,
            seed,
            index,
            rng.randint(*sizes),
            rng.choice(fam.task_types) if fam.task_types else "",
            int(walk["max_walk"]),
            int(walk["pre_walk"]),
        )
        try:
            task = _draft_task(domain_text, domain_file, make_draft(spec))
        except (PipelineError, ValueError):
            continue
        if not task.strips.is_goal(task.strips.init):
            yield task


def family_problems(family: str, n: int, seed: int = 0, sizes: tuple[int, int] | None = None) -> list[str]:
    """``n`` problem texts of a family (see :func:`family_tasks`), e.g. to score a learned domain."""
    return [t.problem_text for t in itertools.islice(family_tasks(family, seed, sizes), n)]


def make_demos(
    family: str,
    n: int,
    seed: int = 0,
    sizes: tuple[int, int] | None = None,
    mode: str = "ff",
    timeout: float = 20.0,
    workers: int = 2,
    max_draws: int | None = None,
    walk: dict | None = None,
) -> list[Demo]:
    """``n`` demonstrations of a family: its problems (:func:`family_tasks`) solved with its reference domain.

    ``mode`` is the planner mode (``ff``; ``bw-optimal`` is far faster for the
    blocksworld families). Problems the planner does not solve within
    ``timeout`` are skipped, so fewer than ``n`` come back only when
    ``max_draws`` (default ``5 n + 10``) drafts run out.
    """
    tasks = family_tasks(family, seed, sizes, max_draws if max_draws is not None else 5 * n + 10, walk=walk)
    demos: list[Demo] = []
    with ThreadPoolExecutor(max(1, workers)) as pool:
        while len(demos) < n:
            batch = []
            for _, task in zip(range(n - len(demos)), tasks, strict=False):
                s = task.strips
                objects = {o: t for o, t in sorted(s.objects.items()) if o not in s.constants}
                batch.append((task, objects, {"family": family, "problem": task.problem_text}))
            if not batch:
                break
            demos += [d for d in pool.map(lambda item: _solve_demo(item, mode, timeout), batch) if d is not None]
    return demos


def _draft_task(domain_text: str, domain_file: str, draft):
    from pipeline.pddl import PlanningTask, parse_task

    if draft.objects is not None and draft.init is not None and draft.goal_pos is not None:
        dom = _domain_cache(domain_text, domain_file)
        strips = dom.instance(draft.objects, draft.init, draft.goal_pos, draft.goal_neg)
        return PlanningTask(domain_text, draft.problem, domain_file, "<generated>", None, strips)
    return parse_task(domain_text, draft.problem, domain_file, "<generated>")


_DOMAINS: dict[tuple[str, str], StripsTask] = {}


def _domain_cache(domain_text: str, domain_file: str) -> StripsTask:
    from pipeline.pddl import domain_task

    key = (domain_file, domain_text)
    if key not in _DOMAINS:
        _DOMAINS[key] = domain_task(domain_text, domain_file)
    return _DOMAINS[key]


def _solve_demo(item, mode: str, timeout: float) -> Demo | None:
    from pipeline.planners import solve

    task, objects, meta = item
    result = solve(task, mode, timeout=timeout, memory_mb=2048)
    if not result.status.found:
        return None
    return Demo(
        objects=objects,
        states=[frozenset(parse_atom(a) for a in s) for s in result.states],
        actions=[parse_atom(a) for a in result.plan],
        problem_file=meta.pop("problem_file", None),
        meta={**meta, "planner": result.planner},
    )


def demos_from_problems(
    domain_text: str,
    problems: Sequence[str],
    mode: str = "ff",
    timeout: float = 20.0,
    workers: int = 2,
    problem_files: Sequence[str | None] | None = None,
) -> list[Demo]:
    """Solve each problem (PDDL text) with the domain and keep the traces; unsolved ones are left out."""
    from pipeline.pddl import parse_task

    items = []
    for i, text in enumerate(problems):
        task = parse_task(domain_text, text)
        s = task.strips
        if s.is_goal(s.init):
            continue
        objects = {o: t for o, t in sorted(s.objects.items()) if o not in s.constants}
        pf = problem_files[i] if problem_files is not None else None
        items.append((task, objects, {"index": i, "problem_file": pf}))
    with ThreadPoolExecutor(max(1, workers)) as pool:
        return [d for d in pool.map(lambda item: _solve_demo(item, mode, timeout), items) if d is not None]


def walk_demos(
    domain_text: str,
    problems: Sequence[str],
    n: int,
    steps: tuple[int, int] = (5, 30),
    seed: int = 0,
) -> list[Demo]:
    """``n`` random walks with the reference domain, each from the initial state of one of ``problems``.

    No planner: every applicable action is equally likely at each step, so the
    walks show actions in situations that goal-directed plans rarely reach.
    """
    from pipeline.pddl import parse_task

    rng = random.Random(f"walks/{seed}")
    tasks = [parse_task(domain_text, p).strips for p in problems]
    demos = []
    for i in range(n):
        task = tasks[i % len(tasks)]
        actions, states = task.random_walk(task.init, rng.randint(*steps), rng)
        objects = {o: t for o, t in sorted(task.objects.items()) if o not in task.constants}
        demos.append(
            Demo(
                objects=objects,
                states=[frozenset(task.state_atoms(st)) for st in states],
                actions=[(a.name, a.args) for a in actions],
                meta={"index": i, "walk": True},
            )
        )
    return demos


def family_demos(family: str, n: int = 40, seed: int = 0, **kw) -> list[Demo]:
    """The family's ``demos.jsonl`` when it has one, else :func:`make_demos`."""
    from pipeline.families import load_family

    fam = load_family(family)
    if fam.demos_file.exists():
        return read_demos(fam.demos_file)
    return make_demos(family, n, seed, **kw)


__all__ = [
    "Demo",
    "InconsistentDemosError",
    "LearnedAction",
    "LearnedModel",
    "Signature",
    "candidate_atoms",
    "demos_from_problems",
    "family_demos",
    "family_problems",
    "family_tasks",
    "learn_from_demos",
    "learn_model",
    "make_demos",
    "read_demos",
    "walk_demos",
    "write_demos",
    "write_domain",
]
