"""Parameters: Table 1 in SI units from YAML, validated with the parameter's name."""

import math

import pytest
from vts_control.core.errors import ConfigFileError, ParameterError
from vts_control.core.parameters import (
    default_config_path, load_config, ModelParameters, RodParameters)
import yaml


def test_default_file_is_table_1_in_si():
    config = load_config(default_config_path())
    model = config.model
    assert model.link_inertia == 0.94 and model.actuator_inertia == 1.15
    assert model.link_mass == 6.81 and model.link_length == 0.362
    assert model.gear_ratio == 80.0 and model.torque_constant == 0.055
    assert model.inductance == pytest.approx(0.8e-3)
    # 173.6 rpm/V -> 60 / (2 pi 173.6) V s/rad
    assert model.back_emf_constant == pytest.approx(0.05501, abs=1e-5)
    assert model.back_emf_constant == pytest.approx(60 / (2 * math.pi * 173.6), rel=1e-12)
    assert config.rod.torsional_rigidity == 15.0
    assert config.model.back_emf_constant == pytest.approx(ModelParameters().back_emf_constant,
                                                           rel=1e-14)


def _write(tmp_path, model=None, rod=None, text=None):
    path = tmp_path / 'params.yaml'
    if text is None:
        params = {}
        if model is not None:
            params['model'] = model
        if rod is not None:
            params['rod'] = rod
        text = yaml.safe_dump({'/**': {'ros__parameters': params}})
    path.write_text(text)
    return path


@pytest.mark.parametrize('name, value', [
    ('link_inertia', -1.0), ('link_inertia', 0.0), ('gear_ratio', float('nan')),
    ('resistance', 'abc'), ('drive_stribeck_velocity', 0.0), ('torque_constant', True)])
def test_invalid_model_value_is_refused_with_its_name(tmp_path, name, value):
    with pytest.raises(ParameterError) as error:
        load_config(_write(tmp_path, model={name: value}))
    assert name in str(error.value)
    assert repr(value) in str(error.value) or str(value) in str(error.value)


def test_unknown_parameter_is_refused(tmp_path):
    with pytest.raises(ParameterError, match='link_inertai'):
        load_config(_write(tmp_path, model={'link_inertai': 1.0}))


def test_inverted_rod_range_is_refused(tmp_path):
    with pytest.raises(ParameterError, match='min_bearing_position'):
        load_config(_write(tmp_path, rod={'min_bearing_position': 0.5,
                                          'max_bearing_position': 0.1}))


@pytest.mark.parametrize('text', ['a: [', '- 1\n- 2\n', 'node: 3\n'])
def test_malformed_file_is_refused(tmp_path, text):
    with pytest.raises(ConfigFileError):
        load_config(_write(tmp_path, text=text))


def test_missing_file_is_refused(tmp_path):
    with pytest.raises(ConfigFileError, match='cannot read'):
        load_config(tmp_path / 'nope.yaml')


def test_rod_defaults_are_the_assumption():
    rod = RodParameters()
    assert (rod.min_bearing_position, rod.max_bearing_position) == (0.04, 0.40)
