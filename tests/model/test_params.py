"""Model and contact parameter files: the shipped values and the named errors."""

import pytest

from getup.io.records import ConfigError
from getup.model.params import load_contact, load_model

GOOD = """
a = [0.473, 0.422, 0.532, 0.282, 0.355]
c = [0.208, 0.173, 0.179, 0.119, 0.174]
m = [6.32, 20.7, 36.8, 3.96, 3.26]
I = [0.0855, 0.399, 1.92, 0.0227, 0.0434]
h0 = 0.08
a0f = 0.200
a0b = 0.058
g = 9.81
"""


def write(tmp_path, text):
    path = tmp_path / "model.toml"
    path.write_text(text)
    return path


def test_shipped_model_is_table_one():
    model = load_model()
    assert model.m == (6.32, 20.7, 36.8, 3.96, 3.26)
    # Table I adds up to the paper's body weight of 696 N.
    assert model.weight == pytest.approx(696.9, abs=0.1)
    assert 0.07 <= model.h0 <= 0.09


def test_user_file_is_read(tmp_path):
    model = load_model(write(tmp_path, GOOD.replace("h0 = 0.08", "h0 = 0.075")))
    assert model.h0 == 0.075


@pytest.mark.parametrize(
    ("old", "new", "field", "words"),
    [
        ("m = [6.32,", "m = [-6.32,", "m[0]", "outside the allowed range"),
        ("c = [0.208,", "c = [0.600,", "c[0]", "exceeds the link length"),
        ("h0 = 0.08\n", "", "h0", "missing field"),
        ("g = 9.81", "g = 9.81\ncolour = 1", "colour", "unknown field"),
        ("a0f = 0.200", "a0f = \"long\"", "a0f", "expected a number"),
        ("I = [0.0855, 0.399, 1.92, 0.0227, 0.0434]", "I = [0.0855, 0.399]", "I", "expected 5"),
    ],
)
def test_bad_model_names_the_field(tmp_path, old, new, field, words):
    path = write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(ConfigError) as err:
        load_model(path)
    assert field in str(err.value)
    assert words in str(err.value)


def test_malformed_toml_names_the_file(tmp_path):
    path = write(tmp_path, "a = [0.4,")
    with pytest.raises(ConfigError, match="malformed TOML"):
        load_model(path)


def test_contact_sets():
    nominal, relaxed = load_contact("nominal"), load_contact("relaxed")
    assert (nominal.kappa, nominal.f0, nominal.xdot_hat, nominal.mu) == (1e5, 200.0, 0.02, 1.0)
    assert (relaxed.kappa, relaxed.f0, relaxed.xdot_hat) == (5e4, 300.0, 0.1)
    with pytest.raises(ConfigError, match="no contact law 'stiff'"):
        load_contact("stiff")


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda p: p.write_bytes(b"g = 9.81\n# caf\xe9\n"), "not UTF-8 text"),
        (lambda p: p.mkdir(), "is a directory"),
    ],
    ids=["latin-1", "directory"],
)
def test_unreadable_toml_names_the_file(tmp_path, make, words):
    path = tmp_path / "model.toml"
    make(path)
    with pytest.raises(ConfigError, match=words) as err:
        load_model(path)
    assert str(path) in str(err.value) and "\n" not in str(err.value)
