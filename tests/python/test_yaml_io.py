"""The one YAML loader (legmotion.yaml_io): bounded input, YAML 1.2 core schema, one-line errors."""
import math

import pytest

from legmotion.yaml_io import (MAX_ALIAS_NODES, MAX_DOCUMENT_BYTES, MAX_MESSAGE_CHARS, HugeInt,
                               LineList, LineMap, YamlError, load_yaml, load_yaml_file)


def refused(text):
    with pytest.raises(YamlError) as e:
        load_yaml(text)
    msg = str(e.value)
    assert "\n" not in msg and len(msg) <= MAX_MESSAGE_CHARS + 20, msg
    return e.value


@pytest.mark.parametrize("text, value", [
    ("55e-3", 0.055), ("1e3", 1000.0), ("-2E+2", -200.0), (".5", 0.5), ("1.", 1.0),
    ("012", 12), ("0o17", 15), ("0x1F", 31), ("-7", -7), ("+3", 3),
])
def test_core_schema_numbers(text, value):
    got = load_yaml(f"v: {text}")["v"]
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("text", ["yes", "no", "on", "off", "y", "1:20", "0b101", "2001-12-14"])
def test_yaml_11_forms_stay_text(text):
    assert load_yaml(f"v: {text}")["v"] == text


def test_special_floats_and_booleans():
    doc = load_yaml("a: .inf\nb: -.Inf\nc: .NaN\nd: true\ne: FALSE\nf: ~\ng:\n")
    assert doc["a"] == math.inf and doc["b"] == -math.inf and math.isnan(doc["c"])
    assert doc["d"] is True and doc["e"] is False and doc["f"] is None and doc["g"] is None


def test_huge_integer_is_finite_checkable():
    v = load_yaml("v: " + "9" * 400)["v"]
    assert isinstance(v, HugeInt) and isinstance(v, int)
    assert float(v) == math.inf and len(repr(v)) < 40 and "400 digits" in repr(v)
    assert float(load_yaml("v: -" + "9" * 400)["v"]) == -math.inf
    assert float(load_yaml("v: " + "9" * 5000)["v"]) == math.inf  # beyond int()'s digit limit
    assert type(load_yaml("v: 12345678901234567890")["v"]) is int  # fits a float: a plain int


def test_lines_and_duplicates_are_remembered():
    doc = load_yaml("a: 1\nb:\n  - x\n  - y\na: 2\n")
    assert isinstance(doc, LineMap) and doc.key_lines["b"] == 2 and doc.duplicates == ["a"]
    assert isinstance(doc["b"], LineList) and doc["b"].item_lines == [3, 4]


def test_document_size_is_bounded(tmp_path):
    refused("a: " + "x" * (MAX_DOCUMENT_BYTES + 1))
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (MAX_DOCUMENT_BYTES + 10))
    with pytest.raises(YamlError, match="larger than 1 MB"):
        load_yaml_file(big)
    with pytest.raises(YamlError, match="larger than 1 MB"):
        load_yaml_file("/dev/zero")  # reads at most 1 MB + 1 byte


def test_unreadable_files(tmp_path):
    with pytest.raises(YamlError, match="cannot read"):
        load_yaml_file(tmp_path / "missing.yaml")
    with pytest.raises(YamlError, match="cannot read"):
        load_yaml_file(tmp_path)
    (tmp_path / "bin.yaml").write_bytes(b"a: \xff\xfe")
    with pytest.raises(YamlError, match="UTF-8"):
        load_yaml_file(tmp_path / "bin.yaml")


@pytest.mark.parametrize("n", [100, 100_000])
def test_nesting_is_bounded(n):
    e = refused("a: " + "[" * n + "]" * n)
    assert "nest" in e.problem and e.line == 1  # ours at 64 levels, or libyaml's at 1000


def test_alias_bomb_is_refused_before_anything_is_built():
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 10):
        refs = ", ".join([f"*a{i - 1}"] * 9)
        lines.append(f"a{i}: &a{i} [{refs}]")
    e = refused("\n".join(lines) + "\n")
    assert f"more than {MAX_ALIAS_NODES}" in e.problem
    # Used as a mapping key (the 316-byte file that wrote a 4.3 MB error line).
    e = refused("\n".join(lines[:6]) + "\n? *a5\n: 1\n")
    assert len(str(e)) <= MAX_MESSAGE_CHARS


def test_moderate_aliases_are_fine():
    doc = load_yaml("t: &t {single_support: 0.7}\nsteps:\n  - *t\n  - *t\n  - <<: *t\n    x: 1\n")
    assert doc["steps"][0] == {"single_support": 0.7} and doc["steps"][2]["x"] == 1


def test_recursive_alias_is_refused():
    refused("a: &a [*a]\n")


def test_syntax_error_names_its_line_on_one_line():
    e = refused("a: 1\nb: [1, 2\nc: 3\n")
    assert e.line is not None and "YAML syntax error" in e.problem


def test_unsupported_tags():
    refused("a: !!binary aGVsbG8=\n")
    refused("a: !!python/object:os.system {}\n")
    refused("a: !custom 1\n")


def test_long_values_are_cut_in_messages():
    e = refused("a: !" + "x" * 5000 + " 1\n")
    assert len(str(e)) <= MAX_MESSAGE_CHARS + 20
