"""config.tomlwrite: whatever it writes, tomllib reads back as the same value."""

from __future__ import annotations

import math
import tomllib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from assembly_sim.config.tomlwrite import toml_text

_TEXT = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=8)
_VALUES = st.recursive(
    st.booleans() | st.integers(-2**63, 2**63 - 1) | st.floats() | _TEXT,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(_TEXT, inner, max_size=3),
    max_leaves=12)


def _same(a, b) -> bool:
    """Equal, with NaN equal to NaN and -0.0 told from 0.0 (bit-for-bit rows)."""
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a)
                                                      == math.copysign(1, b))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    return type(a) is type(b) and a == b


@settings(max_examples=300, deadline=None)
@given(_VALUES)
def test_what_it_writes_reads_back_as_the_same_value(value):
    assert _same(tomllib.loads(f"v = {toml_text(value)}")["v"], value)


def test_tuples_are_arrays_and_keys_any_text():
    assert toml_text((1, 2.5)) == "[1, 2.5]"
    assert tomllib.loads(f"v = {toml_text({'a b': 1})}")["v"] == {"a b": 1}


def test_refuses_what_toml_has_no_text_for():
    with pytest.raises(TypeError, match="no TOML text"):
        toml_text(None)
