"""Overrides beyond the task: the body (``model.*``) and the contact law (``contact.*``).

``getup solve --set KEY=VALUE`` (and a sweep spec) takes the task keys of
:func:`getup.io.task.override_keys`, plus ``model.<field>`` for every field of
:class:`getup.model.params.ModelParams` (``model.m = [6.3, 20.7, 36.8, 4.0, 3.3]``, list-valued
fields as lists of five) and ``contact.<field>`` for every field of
:class:`getup.model.params.ContactParams` (kappa, f0, xdot_hat, mu).

Which stage laws ``contact.*`` changes (:func:`stage_laws`): ``kappa``, ``f0`` and
``xdot_hat`` change the law of the final stage (the paper's problem, ``nominal`` in the
shipped plans) and of every other stage that uses the same law; the relaxed law of
a pseudo-static stage keeps its own values, a numerical device of the plan. ``mu`` changes
every stage's law: friction belongs to the ground, not to the plan.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from getup.io.records import ConfigError, as_dict, build, expect
from getup.io.task import override_keys, parse_overrides
from getup.model.params import ContactParams, ModelParams, load_contact
from getup.solve.plan import StagePlan, load_plan

MODEL_PREFIX = "model."
CONTACT_PREFIX = "contact."
PLAN_WIDE_CONTACT_FIELDS = ("mu",)
"""Contact fields that change every stage's law, not only the final stage's set."""


def model_keys() -> list[str]:
    """``model.a`` ... ``model.g``: every field of the body."""
    return [MODEL_PREFIX + f.name for f in dataclasses.fields(ModelParams)]


def contact_keys() -> list[str]:
    """``contact.kappa``, ``contact.f0``, ``contact.xdot_hat``, ``contact.mu``."""
    return [CONTACT_PREFIX + f.name for f in dataclasses.fields(ContactParams)]


def all_keys() -> list[str]:
    """Every key ``--set`` accepts: the task's, then the body's and the contact law's."""
    return override_keys() + model_keys() + contact_keys()


@dataclass(frozen=True)
class Overrides:
    """``--set`` overrides split by what they change.

    Attributes
    ----------
    task : tuple of str
        ``key=value`` texts for :func:`getup.io.task.load_task`.
    model, contact : tuple of (str, value)
        Field name (without its prefix) and value, in the order given.
    """

    task: tuple[str, ...] = ()
    model: tuple[tuple[str, Any], ...] = ()
    contact: tuple[tuple[str, Any], ...] = ()

    @property
    def physics(self) -> bool:
        """Whether the body or the contact law changes (the shipped poses then may not hold)."""
        return bool(self.model or self.contact)


def split_overrides(texts: Sequence[str]) -> Overrides:
    """Check every ``key=value`` and split them into task, body and contact-law overrides.

    Raises
    ------
    ConfigError
        ``field="overrides"``: not ``key=value``, a key :func:`all_keys` does not list (the
        message lists those it does), or a key given twice.
    """
    task, model, contact = [], [], []
    for text, (key, value) in zip(texts, parse_overrides(texts, all_keys())):
        if key.startswith(MODEL_PREFIX):
            model.append((key.removeprefix(MODEL_PREFIX), value))
        elif key.startswith(CONTACT_PREFIX):
            contact.append((key.removeprefix(CONTACT_PREFIX), value))
        else:
            task.append(text)
    return Overrides(tuple(task), tuple(model), tuple(contact))


def field_values(values: Any, prefix: str, field: str = "values") -> list[tuple[str, Any]]:
    """Field changes as (name, value) pairs: from a mapping or a sequence of pairs, a name
    with or without its ``prefix`` (``model.``); anything else is a ConfigError of ``field``."""
    if isinstance(values, Mapping):
        values = list(values.items())
    if isinstance(values, str | bytes) or not isinstance(values, Sequence):
        raise ConfigError(f"expected (field, value) pairs or a mapping, got {values!r} (a "
                          f"KEY=VALUE text goes through split_overrides)", field=field)
    out = []
    for item in values:
        if not (isinstance(item, Sequence) and not isinstance(item, str) and len(item) == 2
                and isinstance(item[0], str)):
            raise ConfigError(f"expected a (field, value) pair, got {item!r}", field=field)
        out.append((item[0].removeprefix(prefix), item[1]))
    return out


def _replaced(cls: type, record: Any, values: Sequence[tuple[str, Any]], prefix: str) -> Any:
    """``record`` with ``values`` put in, validated like a file; errors said of the override."""
    expect(record, cls, prefix.rstrip(".") or "record", f"a {cls.__name__}")
    values = field_values(values, prefix)
    if not values:
        return record
    table = as_dict(record)
    table.update(dict(values))
    try:
        return build(cls, table, prefix=prefix)
    except ConfigError as exc:
        text = str(exc)
        field = text.split(":", 1)[0].split("[", 1)[0]
        keys = tuple(prefix + name for name, _ in values)
        if field in keys:
            raise ConfigError(text, overrides=(field,), direct=True) from None
        raise ConfigError(text, overrides=keys) from None


def apply_model(model: ModelParams, values: Sequence[tuple[str, Any]]) -> ModelParams:
    """``model`` with some fields replaced (``[("m", [...]), ("h0", 0.09)]``), validated.

    Parameters
    ----------
    model : ModelParams
    values : sequence of (str, Any), or mapping
        Field name (with or without ``model.``) and value.

    Returns
    -------
    ModelParams

    Raises
    ------
    ConfigError
        A value out of range or of the wrong length, said of its ``model.*`` override.
    """
    return _replaced(ModelParams, model, values, MODEL_PREFIX)


def apply_contact(law: ContactParams, values: Sequence[tuple[str, Any]]) -> ContactParams:
    """``law`` with some of kappa (N/m), f0 (N), xdot_hat (m/s), mu (-) replaced, validated.

    Parameters
    ----------
    law : ContactParams
    values : sequence of (str, Any), or mapping
        Field name (with or without ``contact.``) and value.

    Returns
    -------
    ContactParams

    Raises
    ------
    ConfigError
        A value out of range, said of its ``contact.*`` override.
    """
    return _replaced(ContactParams, law, values, CONTACT_PREFIX)


def stage_laws(plan: StagePlan, values: Sequence[tuple[str, Any]] = ()) -> list[ContactParams]:
    """The contact law of each stage of ``plan`` with the ``contact.*`` overrides applied.

    kappa, f0 and xdot_hat go to the stages whose law is the final stage's; mu
    (:data:`PLAN_WIDE_CONTACT_FIELDS`) to every stage.

    Parameters
    ----------
    plan : StagePlan
        A plan with stages (not a portfolio).
    values : sequence of (str, Any)
        ``contact.*`` overrides: field name (without ``contact.``) and value.

    Returns
    -------
    list of ContactParams
        One a stage, in the plan's order.
    """
    final = plan.stages[-1].contact
    laws = []
    for stage in plan.stages:
        mine = [(k, v) for k, v in values
                if stage.contact == final or k in PLAN_WIDE_CONTACT_FIELDS]
        laws.append(apply_contact(load_contact(stage.contact), mine))
    return laws


def plan_laws(plan: StagePlan, values: Sequence[tuple[str, Any]] = ()) -> list[ContactParams]:
    """:func:`stage_laws` of any plan; for a portfolio, its first member's.

    Each member of a portfolio gets the overrides applied to its own stages
    (``solve_task(contact_overrides=...)``); the first member's laws are those a caller
    checks the overrides with and computes the poses for (the shipped portfolios' members
    all end with the ``nominal`` set, so their final laws agree).

    Parameters
    ----------
    plan : StagePlan
        A plan with stages or a portfolio.
    values : sequence of (str, Any)
        ``contact.*`` overrides: field name (without ``contact.``) and value.

    Returns
    -------
    list of ContactParams
        One a stage of the plan (a portfolio: of its first member).
    """
    if not plan.portfolio:
        return stage_laws(plan, values)
    for member in plan.portfolio[1:]:
        stage_laws(load_plan(member), values)  # a bad value is refused for every member
    return stage_laws(load_plan(plan.portfolio[0]), values)

