import pytest

from intentionnet_common.config import ConfigError, load_yaml, merge_config

DEFAULTS = {'rate_hz': 10.0, 'topics': {'cmd': 'cmd_vel'}, 'enabled': True}


def test_overrides_replace_defaults_and_ints_become_floats():
    merged = merge_config(DEFAULTS, {'rate_hz': 5, 'topics': {'cmd': 'teleop/cmd_vel'}})
    assert merged == {'rate_hz': 5.0, 'topics': {'cmd': 'teleop/cmd_vel'}, 'enabled': True}


def test_unknown_key_names_the_file_and_key():
    with pytest.raises(ConfigError, match=r'f\.yaml: unknown key "topics\.cmdd"'):
        merge_config(DEFAULTS, {'topics': {'cmdd': 'x'}}, 'f.yaml')


def test_wrong_type_is_rejected():
    with pytest.raises(ConfigError, match='"enabled" must be a boolean'):
        merge_config(DEFAULTS, {'enabled': 'yes'}, 'f.yaml')


def test_load_yaml_errors_name_the_file(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('a: [1, 2')
    with pytest.raises(ConfigError, match=r'bad\.yaml: not valid YAML'):
        load_yaml(bad)
    with pytest.raises(ConfigError, match=r'missing\.yaml: file not found'):
        load_yaml(tmp_path / 'missing.yaml')
    listing = tmp_path / 'list.yaml'
    listing.write_text('- 1\n')
    with pytest.raises(ConfigError, match='expected a mapping'):
        load_yaml(listing)
