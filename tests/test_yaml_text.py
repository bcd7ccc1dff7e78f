"""YAML as the bench reads it: YAML 1.1 plus exponent notation as numbers (1e-3 is 0.001)."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from bench.cli import main
from bench.config.yaml_text import YAMLError, parse_yaml


@pytest.mark.parametrize("text, value", [
    ("1e-3", 0.001), ("1E5", 1e5), (".5e-2", 0.005), ("-2.e+4", -2e4), ("+3e0", 3.0), ("1_0e2", 1e3),
    ("1.5e-3", 0.0015),                 # YAML 1.1's own float (dot and signed exponent) as before
])
def test_exponent_notation_is_a_float(text, value):
    got = parse_yaml(text)
    assert type(got) is float and got == value


@pytest.mark.parametrize("text", ['"1e-3"', "'1E5'", "1e", "e5", "1e-3x", "x1e3", "1e-3.5", "0x1e3"])
def test_quoted_or_malformed_exponents_stay_what_yaml_makes_of_them(text):
    assert not isinstance(parse_yaml(text), float)


def _two_axis(tmp_path, entry: str):
    """The two-axis scenario with its inner-loop gain D_xi written inline, one entry as given."""
    path = tmp_path / f"s{abs(hash(entry))}.yaml"
    path.write_text(f"""\
extends: two_axis_baseline
duration_s: 4.0
controller:
  type: state_space
  matrices:
    A: [[-1.0, 0.5], [0.0, -2.0]]
    B: [[1.0, 0.0], [0.0, 1.0]]
    C1: [[1.0, 0.0], [0.0, 1.0]]
    C2: [[1.0, 0.0], [0.0, 1.0]]
    D_xi: [[-0.5, {entry}], [0.0, -0.5]]
    A_phi: [[0.0, 0.0], [0.0, 0.0]]
    B_phi: [[1.0, 0.0], [0.0, 1.0]]
    C_phi: [[4.0, 0.0], [0.0, 6.0]]
    D_phi: [[3.0, 0.0], [0.0, 3.0]]
""")
    return path


def test_1e_minus_3_in_an_inline_matrix_flies_as_0_001(tmp_path):
    runs = {}
    for entry in ("1e-3", "0.001"):
        out = tmp_path / f"out_{entry}"
        assert main(["run", str(_two_axis(tmp_path, entry)), "--out", str(out), "--no-plots"]) == 0
        runs[entry] = (json.loads((out / "summary.json").read_text()), pd.read_parquet(out / "log.parquet"))
    assert runs["1e-3"][0]["design"]["matrices"]["D_xi"] == [[-0.5, 0.001], [0.0, -0.5]]
    pd.testing.assert_frame_equal(runs["1e-3"][1], runs["0.001"][1])
    assert runs["1e-3"][1]["u_0"].abs().max() > 0                  # the gain was flown


@pytest.mark.parametrize("entry", ['"1e-3"', "gain"])
def test_text_in_an_inline_matrix_is_still_refused(tmp_path, capsys, entry):
    path = _two_axis(tmp_path, entry)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert f"{path}: key 'controller.matrices.D_xi': non-numeric entries" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("text, key, lines", [
    ("duration_s: 2\ndt_s: 0.01\nduration_s: 3\n", "duration_s", (3, 1)),
    ("nn: {gamma1: 5, gamma1: 7}\n", "gamma1", (1, 1)),   # the same line
    ("cases:\n  a:\n    - {type: cg_shift, aft_in: 1, aft_in: 2}\n", "aft_in", (3, 3)),
])
def test_a_key_given_twice_is_refused_with_both_lines(text, key, lines):
    """YAML forbids it and PyYAML kept the last value silently (a 3-s run for a 2-s file)."""
    with pytest.raises(YAMLError, match=rf"line {lines[0]}, .*'{key}' is given twice \(first on line {lines[1]}\)"):
        parse_yaml(text)


def test_a_merge_key_may_still_be_overridden():
    assert parse_yaml("base: &b {p: 1, q: 2}\nm: {<<: *b, p: 3}\n")["m"] == {"p": 3, "q": 2}


def test_a_date_is_read_as_its_text_and_types_json_lacks_are_refused():
    """YAML 1.1 reads 2020-01-01 as a datetime.date and !!binary as bytes: neither can be written
    to a run's JSON summary, which raised a TypeError after the flight."""
    assert parse_yaml("d: 2020-01-01\nt: 2001-12-14 21:59:43.10\n") == {"d": "2020-01-01",
                                                                        "t": "2001-12-14 21:59:43.10"}
    for text, tag in (("a: !!binary aGVsbG8=\n", "!!binary"), ("a: !!set {1: null}\n", "!!set"),
                      ("a: !!omap [{b: 1}]\n", "!!omap"), ("a: !!pairs [{b: 1}]\n", "!!pairs")):
        with pytest.raises(YAMLError, match=f"line 1, column 4: a YAML {tag} value"):
            parse_yaml(text)
