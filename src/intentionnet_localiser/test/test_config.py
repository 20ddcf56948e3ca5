"""config/localiser.yaml names only parameters the node declares, with the declared types."""

from __future__ import annotations

from pathlib import Path

from intentionnet_common.config import load_yaml
from intentionnet_localiser.localiser import LocaliserConfig, config_from_parameters
from intentionnet_localiser.localiser_node import PARAMS

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'localiser.yaml'


def test_every_configured_parameter_is_declared_with_its_type():
    values = load_yaml(CONFIG)['/**']['ros__parameters']
    unknown = sorted(set(values) - set(PARAMS))
    assert not unknown, f'{CONFIG}: unknown parameters {unknown}'
    wrong = {name: value for name, value in values.items() if type(value) is not type(PARAMS[name].default)}
    assert not wrong, f'{CONFIG}: types differ from the declared defaults: {wrong}'


def test_the_node_defaults_build_the_default_localiser_config():
    defaults = {name: spec.default for name, spec in PARAMS.items()}
    assert config_from_parameters(defaults) == LocaliserConfig()
