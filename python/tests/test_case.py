"""ripples.Case: the command line's schema, defaults and messages, from a dict, TOML text or a file."""
import os
import subprocess

import pytest

import ripples

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI_DATA = os.path.join(REPO, "tests", "data", "cli")


def ripples_config(executable, *args):
    """`ripples config [file]`: the effective configuration the command line prints."""
    return subprocess.run([executable, "config", *args], check=True, capture_output=True, text=True).stdout


def test_the_default_case_is_the_command_lines(ripples_executable):
    assert ripples.Case().to_toml() == ripples_config(ripples_executable)


def test_a_case_file_gives_the_command_lines_configuration(ripples_executable):
    path = os.path.join(CLI_DATA, "small_transport.toml")
    case = ripples.Case.from_file(path)
    assert case.to_toml() == ripples_config(ripples_executable, path)
    with open(path) as f:
        assert ripples.Case.from_toml(f.read(), base_dir=CLI_DATA) == case


def test_nested_and_dotted_keys_are_the_same_case():
    nested = ripples.Case({"wind": {"u_star": 4.5}, "domain": {"lx": 80}})
    dotted = ripples.Case({"wind.u_star": 4.5, "domain.lx": 80})
    assert nested == dotted
    assert nested["wind.u_star"] == 4.5 and nested["domain.lx"] == 80
    assert nested["bed.count"] == ripples.Case()["bed.count"]  # the rest is the default


def test_the_effective_dict_reads_back_to_the_same_case():
    case = ripples.Case({"wind.shields": 0.08, "bed.count": 700, "output.track": [1, 5]})
    again = ripples.Case(case.to_dict())
    assert again == case


def test_replace_changes_only_the_keys_given():
    base = ripples.Case({"wind.u_star": 5, "bed.count": 900})
    changed = base.replace({"wind.u_star": 7})
    assert changed["wind.u_star"] == 7 and changed["bed.count"] == 900
    assert base["wind.u_star"] == 5  # the original is unchanged
    # A forcing given instead of u_star: the user's keys are merged, not the effective ones
    # (which hold u_star = 6 by default and would contradict shields).
    assert ripples.Case().replace({"wind.shields": 0.05})["wind.shields"] == 0.05


@pytest.mark.parametrize("config, words", [
    ({"wind.u_starr": 4}, ["unknown key 'wind.u_starr'", "u_star"]),
    ({"wind": {"u_star": "fast"}}, ["wind.u_star", "expected a number"]),
    ({"bed.count": -3}, ["bed.count"]),
    ({"time": 5}, ["time"]),
    ({"wind.u_star": None}, ["wind.u_star", "None"]),
    ({"output.track": [1, object()]}, ["output.track[1]", "no TOML form"]),
    ({"wind": {"u_star": 4, "shields": 0.1}}, ["shields"]),
])
def test_a_bad_case_raises_config_error_naming_the_key(config, words):
    with pytest.raises(ripples.ConfigError) as e:
        ripples.Case(config)
    for w in words:
        assert w in str(e.value), (w, str(e.value))
    assert isinstance(e.value, ValueError)


def test_bad_toml_and_missing_files_raise_config_error(tmp_path):
    with pytest.raises(ripples.ConfigError, match="the case given as TOML text"):
        ripples.Case.from_toml("[wind\nu_star = 3")
    missing = tmp_path / "nope.toml"
    with pytest.raises(ripples.ConfigError, match="nope.toml"):
        ripples.Case.from_file(missing)


def test_contradictions_between_keys_raise_config_error(tmp_path):
    # A box shorter than three of its grains: refused when the case is made, as `ripples run` does.
    with pytest.raises(ripples.ConfigError, match="domain.lx = 2 is too small"):
        ripples.Case({"domain.lx": 2})
    # A duration given to run() is checked like the command line's --duration; nothing is written.
    out = tmp_path / "never_written"
    with pytest.raises(ripples.ConfigError, match="time.duration"):
        ripples.run(ripples.Case(), out, duration=-1)
    assert not out.exists()


def test_unknown_keys_of_the_result_raise_key_error():
    with pytest.raises(KeyError, match="wind.nothing"):
        ripples.Case()["wind.nothing"]
