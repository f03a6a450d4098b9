"""The TOML files users write (study specs, scenario files) are read once."""

from __future__ import annotations

import pytest

from finite_time_ctrl._toml import MAX_BYTES, read_toml, table
from finite_time_ctrl.exceptions import SettingError


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(
        FileNotFoundError, match="scenario file not found: .*x.toml"
    ):
        read_toml(tmp_path / "x.toml", "scenario file", {"a"})


def test_oversized_bad_and_unknown_are_refused(tmp_path):
    big = tmp_path / "big.toml"
    big.write_text("a = 1\n" + "#" * MAX_BYTES)
    with pytest.raises(SettingError, match="at most"):
        read_toml(big, "study spec", {"a"})
    bad = tmp_path / "bad.toml"
    bad.write_text("a = [")
    with pytest.raises(SettingError, match="is not a TOML study spec"):
        read_toml(bad, "study spec", {"a"})
    other = tmp_path / "other.toml"
    other.write_text("a = 1\nb = 2\n")
    with pytest.raises(SettingError, match=r"unknown keys \['b'\]"):
        read_toml(other, "study spec", {"a"})
    assert read_toml(other, "study spec", {"a", "b"}) == {"a": 1, "b": 2}


def test_a_table_that_is_not_one_is_named():
    assert table({}, "robot", "f.toml") == {}
    with pytest.raises(SettingError, match="robot must be a table"):
        table({"robot": 3}, "robot", "f.toml")
