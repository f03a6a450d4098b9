"""The files users write (study specs, scenario and gains files)."""

from __future__ import annotations

import pytest

from finite_time_ctrl._user_files import MAX_BYTES, read_text, read_toml, table
from finite_time_ctrl.exceptions import GainError, SettingError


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


def test_text_is_utf8_a_byte_order_mark_dropped(tmp_path):
    """An editor's BOM is not part of the text; other encodings are named."""
    marked = tmp_path / "g.json"
    marked.write_bytes(b"\xef\xbb\xbf" + '{"Kp": 1}'.encode())
    assert read_text(marked, "gains file") == '{"Kp": 1}'
    latin = tmp_path / "l.toml"
    latin.write_bytes("name = 'caf\xe9'".encode("latin-1"))
    with pytest.raises(GainError, match="a gains file is UTF-8 text"):
        read_text(latin, "gains file", GainError)
    # read_toml reads through it: a BOM-marked spec parses.
    spec = tmp_path / "s.toml"
    spec.write_bytes(b"\xef\xbb\xbf" + b"a = 1\n")
    assert read_toml(spec, "study spec", {"a"}) == {"a": 1}


def test_a_folder_is_not_a_file(tmp_path):
    with pytest.raises(
        SettingError, match="a study spec is a regular file; got a directory"
    ):
        read_text(tmp_path, "study spec")
