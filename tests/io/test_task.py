"""Bad input at the edges: unreadable task files, ``--set`` keys, missing sub-command modules."""

import pytest

from getup.io.records import ConfigError
from getup.io.task import apply_overrides, load_task, override_keys


@pytest.mark.parametrize("key", ["name", "description", "q_start_nominal", "q_goal_nominal",
                                 "weights", "bounds"])
def test_set_accepts_only_the_listed_keys(key):
    assert key not in override_keys()
    with pytest.raises(ConfigError) as err:
        load_task("T1", [f"{key}=[0.1, 0.2, 0.3, 0.4, 0.5]" if "q_" in key else f"{key}='x'"])
    message = str(err.value)
    assert message.startswith(f"overrides: {key}: unknown key") and "\n" not in message
    assert (err.value.field, err.value.key) == ("overrides", key)
    assert all(k in message for k in override_keys())


def test_every_listed_key_can_be_set():
    task = load_task("T1")
    for key in override_keys():
        node = task
        for part in key.split("."):
            node = getattr(node, part)
        value = list(node) if isinstance(node, tuple) else node
        table = apply_overrides({"weights": {}, "bounds": {}}, [f"{key}={value!r}"])
        for part in key.split("."):
            table = table[part]
        assert table == value, key


def test_an_empty_contact_set_is_refused_as_the_override_that_gave_it():
    with pytest.raises(ConfigError, match=r"^active_contacts: empty; the set F needs at least "
                                          r"one of 1..5 .*\(given as an override\)"):
        load_task("T1", ["active_contacts=[]"])


@pytest.mark.parametrize("overrides", ["N=60", b"N=60", 60, ("N=60", 7)])
def test_overrides_are_a_list_of_strings(overrides):
    with pytest.raises(ConfigError) as caught:
        load_task("T4", overrides)
    assert caught.value.field == "overrides" and "KEY=VALUE string" in str(caught.value)
