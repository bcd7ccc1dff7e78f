"""Scenario validation: one clear message naming file and key, exit status 2, no traceback."""

import pytest

from bench.cli import main
from bench.errors import ScenarioError
from bench.config.scenario import SCENARIO_DIR, load_scenario, read_mapping

BASE = """\
plant: {type: simple_true}
controller: {type: simple_pi_state_feedback}
command: {type: square_wave, amplitude: 1.0}
duration_s: 10.0
dt_s: 0.001
"""


def write(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_valid_minimal_scenario_loads(tmp_path):
    sc, _ = load_scenario(write(tmp_path, BASE))
    assert sc.n_steps == 10000 and not sc.nn.enabled


@pytest.mark.parametrize("extra, key, words", [
    ("nn: {gama1: 5}\n", "nn.gama1", "unknown key"),
    ("nn: {gamma1: fast}\n", "nn.gamma1", "number"),
    ("nn: {hidden_neurons: 0}\n", "nn.hidden_neurons", "greater than or equal to 1"),
    # pydantic's lax mode flew these as 1.0 and 5.0 (and a 1 in the Q diagonal)
    ("nn: {gamma1: true}\n", "nn.gamma1", "got true, a boolean"),
    ("nn: {gamma1: '5'}\n", "nn.gamma1", "got '5', a text: write the number without quotes"),
    ("nn: {q_diag: [1, true, 1]}\n", "nn.q_diag.1", "got true, a boolean"),
])
def test_bad_keys_are_named(tmp_path, extra, key, words):
    p = write(tmp_path, BASE + extra)
    with pytest.raises(ScenarioError) as err:
        load_scenario(p)
    msg = str(err.value)
    assert str(p) in msg and f"'{key}'" in msg and words in msg


def test_missing_required_key(tmp_path):
    p = write(tmp_path, BASE.replace("duration_s: 10.0\n", ""))
    with pytest.raises(ScenarioError, match=r"'duration_s': required key is missing"):
        load_scenario(p)


def test_non_physical_step(tmp_path):
    with pytest.raises(ScenarioError, match=r"'dt_s'.*greater than 0"):
        load_scenario(write(tmp_path, BASE.replace("dt_s: 0.001", "dt_s: 0")))


def test_overrides_follow_the_same_rules(tmp_path):
    p = write(tmp_path, BASE)
    sc, resolved = load_scenario(p, ["nn.gamma1=50", "duration_s=4"])
    assert sc.nn.gamma1 == 50.0 and sc.duration_s == 4.0 and resolved["nn"]["gamma1"] == 50
    with pytest.raises(ScenarioError, match=r"'nn.gamma_one': unknown key"):
        load_scenario(p, ["nn.gamma_one=50"])
    with pytest.raises(ScenarioError, match=r"'dt_s'"):
        load_scenario(p, {"dt_s": -1})


def test_a_section_given_whole_by_set_merges_as_in_a_file(tmp_path):
    """``--set nn={gamma1: 50}`` is ``nn: {gamma1: 50}`` in a file that extends the scenario:
    it replaced the section, so ``enabled: true`` was lost and the baseline flew."""
    sc, _ = load_scenario("simple_augmented", ["nn={gamma1: 50}"])
    assert sc.nn.enabled and sc.nn.gamma1 == 50.0 and sc.nn.k_z == 10.0
    sc, _ = load_scenario("simple_augmented", {"command": {"amplitude": 2.0}})
    assert sc.command.amplitude == 2.0 and sc.command.type == "square_wave"
    child = write(tmp_path, "extends: simple_augmented\nnn: {gamma1: 50}\n")
    assert load_scenario(child)[0].nn == load_scenario("simple_augmented", ["nn={gamma1: 50}"])[0].nn
    # a new type replaces the section whole, as extends does (a square wave's period_s would be unknown)
    sc, _ = load_scenario("simple_augmented", ["command={type: sine, amplitude: 1, frequency_rad_s: 1}"])
    assert sc.command.type == "sine"


def test_a_file_named_without_its_yaml_suffix_is_found_as_a_shipped_name_is(tmp_path, monkeypatch):
    """``bench run my/wing`` and ``extends: sub/parent`` find ``.yaml`` files, as ``simple_augmented``
    finds the shipped one: they were "no such scenario file"; a shipped name still comes first."""
    from bench.config.scenario import resolve_path
    from bench.studies.sweep.cases import resolve_sweep_path
    (tmp_path / "sub").mkdir()
    write(tmp_path, "extends: simple_augmented\nnn: {gamma1: 7}\n", "sub/parent.yaml")
    child = write(tmp_path, "extends: sub/parent\nduration_s: 2\n", "child.yaml")
    sc, _ = load_scenario(tmp_path / "child")
    assert sc.nn.gamma1 == 7.0 and sc.duration_s == 2.0 and sc.nn.enabled
    assert resolve_path(tmp_path / "child") == child
    write(tmp_path, "base: simple_augmented\ngrid: {nn.k_z: [1]}\n", "s.yaml")
    assert resolve_sweep_path(tmp_path / "s") == tmp_path / "s.yaml"
    monkeypatch.chdir(tmp_path)
    write(tmp_path, BASE, "simple_augmented.yaml")
    assert resolve_path("simple_augmented") == SCENARIO_DIR / "simple_augmented.yaml"


def test_a_parent_that_names_a_requirements_file_is_a_scenario_fragment(tmp_path):
    """``requirements: flight`` in a fragment names a file: it is no requirements file itself."""
    write(tmp_path, "requirements: flight\nnn: {gamma1: 3}\n", "part.yaml")
    child = write(tmp_path, "extends: [flying_wing_600_augmented, part.yaml]\n", "child.yaml")
    sc, _ = load_scenario(child)
    assert sc.requirements == "flight" and sc.nn.gamma1 == 3.0


def test_extends_merges_over_the_parent(tmp_path):
    write(tmp_path, BASE, "parent.yaml")
    child = write(tmp_path, "extends: parent.yaml\nnn: {enabled: true, k_v: 3}\n", "child.yaml")
    sc, _ = load_scenario(child)
    assert sc.nn.enabled and sc.nn.k_v == 3.0 and sc.duration_s == 10.0


def test_cli_reports_bad_scenario_with_status_2(tmp_path, capsys):
    p = write(tmp_path, BASE + "nn: {gama1: 5}\n")
    assert main(["run", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "nn.gama1" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_cli_bad_override_syntax(tmp_path, capsys):
    assert main(["run", str(write(tmp_path, BASE)), "--set", "nn.gamma1"]) == 2
    assert "KEY=VALUE" in capsys.readouterr().err


def test_unknown_scenario_name(capsys):
    assert main(["run", "no_such_scenario"]) == 2
    assert "no such scenario" in capsys.readouterr().err


def test_a_section_whose_type_changes_replaces_the_parents_section(tmp_path):
    """extends merges section by section, but the keys of one plant or controller type mean
    nothing to another: a new ``type`` replaces the parent's section whole."""
    child = tmp_path / "child.yaml"
    child.write_text(f"extends: {SCENARIO_DIR / 'simple_baseline.yaml'}\n"
                     "controller: {type: state_space, matrices: {A: [[0.0]], B: [[1.0]], C1: [[1.0]],"
                     " C2: [[1.0]], D_xi: [[0.0]], A_phi: [[0.0]], B_phi: [[1.0]], C_phi: [[1.0]],"
                     " D_phi: [[0.0]]}}\n")
    merged = read_mapping(child)
    assert set(merged["controller"]) == {"type", "matrices"}          # no k_p, k_i, k_state left
    assert merged["plant"]["type"] == "simple_true"                   # same type: still merged


def test_extends_takes_a_list_of_parents_merged_in_order(tmp_path):
    (tmp_path / "a.yaml").write_text("duration_s: 5.0\ndt_s: 0.01\n")
    (tmp_path / "b.yaml").write_text("duration_s: 7.0\n")
    child = tmp_path / "c.yaml"
    child.write_text(f"extends: [{SCENARIO_DIR / 'simple_baseline.yaml'}, a.yaml, b.yaml]\n")
    merged = read_mapping(child)
    assert (merged["duration_s"], merged["dt_s"]) == (7.0, 0.01)
    assert merged["controller"]["type"] == "simple_pi_state_feedback"


def test_a_polynomial_plant_with_a_wrong_shape_names_the_matrix():
    with pytest.raises(ScenarioError, match=r"key 'plant'.*F: expected 2 rows of 6 entries"):
        load_scenario("two_axis_baseline", {"plant.F": [[1.0, 0.0], [0.0, 1.0]]})


def test_a_bad_set_names_the_command_line_not_the_scenario_file(capsys):
    from bench.cli import main
    assert main(["run", "simple_augmented", "--set", "nn.k_zz=5", "--out", "unused"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("bench: error: --set nn.k_zz=5 (command line): key 'nn.k_zz': unknown key"), err
    assert "(scenario simple_augmented.yaml)" in err
    assert len(err.splitlines()) == 1


def test_a_problem_in_the_file_still_names_the_file_when_a_set_is_given(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("extends: simple_augmented\nnn: {gama1: 5}\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(bad, ["nn.k_z=2"])
    assert str(info.value).startswith(f"{bad}: key 'nn.gama1': unknown key")


def test_a_misspelled_scenario_name_suggests_the_nearest_shipped_ones(capsys):
    from bench.cli import main
    assert main(["run", "simple_augmentd", "--out", "unused"]) == 2
    err = capsys.readouterr().err
    assert "did you mean simple_augmented" in err and "bench list" in err


# ------------------------------------------------- relative paths in a file that is extended
def test_a_shipped_parents_relative_matrix_file_is_found_from_another_directory(tmp_path):
    """lqr_300_baseline writes ``matrices: ../data/lqr/...`` relative to itself; a scenario
    elsewhere that extends it flies the same matrices, not a file beside itself."""
    mine = write(tmp_path, "extends: lqr_300_baseline\nduration_s: 1\n")
    scenario, _ = load_scenario(mine)
    shipped, _ = load_scenario("lqr_300_baseline")
    assert scenario.controller.matrix_file == shipped.controller.matrix_file
    assert scenario.controller.matrix_file.is_file()
    assert scenario.controller.design.A.tolist() == shipped.controller.design.A.tolist()


def test_a_relative_model_directory_is_taken_beside_the_parent_that_writes_it(tmp_path):
    from bench.sim.plants.flying_wing import PROJECT_ROOT
    parent_dir, child_dir = tmp_path / "shared", tmp_path / "mine"
    parent_dir.mkdir()
    child_dir.mkdir()
    (parent_dir / "wing").symlink_to(PROJECT_ROOT / "aircraft" / "flying_wing")
    (parent_dir / "base.yaml").write_text(
        f"extends: {SCENARIO_DIR / 'flying_wing_300_baseline.yaml'}\n"
        "plant: {model: ./wing}\n")
    child = write(child_dir, "extends: ../shared/base.yaml\nduration_s: 1\n")
    assert read_mapping(child)["plant"]["model"] == str((parent_dir / "wing").resolve())


def test_a_parent_beside_the_file_keeps_its_relative_paths_as_written():
    """Same directory, same meaning: the shipped LQR pair's mapping (and so its log's
    metadata) keeps the path as the file writes it."""
    augmented = read_mapping(SCENARIO_DIR / "lqr_300_augmented.yaml")
    assert augmented["controller"]["matrices"] == "../data/lqr/lqr_alpha_300.mat"


def test_a_relative_matrix_file_in_the_file_itself_is_still_beside_it(tmp_path):
    (tmp_path / "sub").mkdir()
    mine = write(tmp_path / "sub", "extends: lqr_300_baseline\ncontroller: {matrices: gains.mat}\n")
    with pytest.raises(ScenarioError, match=r"controller\.matrices.*sub/gains\.mat"):
        load_scenario(mine)


@pytest.mark.parametrize("x0, words", [("[1.0]", "expected 2 entries, got 1"),
                                       ("[]", "expected 2 entries, got 0"),
                                       ("[1.0, 2.0, 3.0]", "expected at most 2 entries, got 3")])
def test_a_fixed_length_list_of_the_wrong_length_is_one_line_on_the_list(tmp_path, x0, words):
    p = write(tmp_path, BASE.replace("plant: {type: simple_true}", f"plant: {{type: simple_true, x0: {x0}}}"))
    with pytest.raises(ScenarioError) as err:
        load_scenario(p)
    lines = str(err.value).splitlines()
    assert len(lines) == 1 and "key 'plant.x0'" in lines[0] and words in lines[0], lines


def test_overlapping_doublets_are_refused(tmp_path):
    """A doublet train whose doublets (2 hold_s each) are longer than their period would
    schedule a transition before the previous doublet's last: not a doublet train."""
    text = BASE.replace("command: {type: square_wave, amplitude: 1.0}",
                        "command: {type: doublet_train, amplitude: 1.0, hold_s: 30, period_s: 10}")
    with pytest.raises(ScenarioError, match=r"key 'command': the doublets overlap: each lasts 2 hold_s = 60 s"):
        load_scenario(write(tmp_path, text))
    load_scenario(write(tmp_path, text.replace("period_s: 10", "period_s: 60")))   # back to back: fine


def test_a_law_section_without_its_own_build_is_not_a_law():
    """The base of the adaptive laws' sections builds nothing: a new law must say how it builds."""
    from bench.config.scenario import AdaptiveLawConfig
    with pytest.raises(NotImplementedError):
        AdaptiveLawConfig().build_law(None)
