import pytest

from intentionnet_common.config import ConfigError
from intentionnet_common.params import Param, values_from_file

TABLE = {'rate_hz': Param(10.0, 'a rate', 1.0, 100.0), 'mirror': Param(False, 'a switch'),
         'stride': Param(0, 'a count', 0, 10), 'name': Param('', 'a name')}


def params_file(tmp_path, body: str):
    path = tmp_path / 'node.yaml'
    path.write_text('/**:\n  ros__parameters:\n' + ''.join(f'    {line}\n' for line in body.splitlines()))
    return path


def test_a_node_parameter_file_gives_its_values_and_the_table_the_rest(tmp_path):
    values = values_from_file(TABLE, params_file(tmp_path, 'rate_hz: 20.0\nmirror: true\nother_node_key: 3'))
    assert values == {'rate_hz': 20.0, 'mirror': True, 'stride': 0, 'name': ''}


@pytest.mark.parametrize('body, message', [
    ('rate_hz: 20', r'node\.yaml: "rate_hz" must be float, got 20'),   # ROS parameters are statically typed
    ('mirror: 1', r'"mirror" must be bool'),
    ('stride: 11', r'node\.yaml: "stride" must be in \[0, 10\], got 11'),
    ('rate_hz: 0.5', r'"rate_hz" must be in'),
])
def test_a_value_the_node_would_refuse_is_an_error_naming_the_file_and_key(tmp_path, body, message):
    with pytest.raises(ConfigError, match=message):
        values_from_file(TABLE, params_file(tmp_path, body))


def test_a_file_without_ros_parameters_is_refused(tmp_path):
    plain = tmp_path / 'plain.yaml'
    plain.write_text('rate_hz: 20.0\n')
    with pytest.raises(ConfigError, match=r'plain\.yaml: expected "/\*\*: ros__parameters'):
        values_from_file(TABLE, plain)
