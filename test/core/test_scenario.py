"""Scenario files: the shipped ones load; bad ones are refused with the field."""

import glob
import os

import pytest

from vts_control.core.errors import ConfigFileError
from vts_control.core.scenario import load_scenario

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.mark.parametrize('path', sorted(glob.glob(os.path.join(ROOT, 'config', 'scenarios',
                                                               '*.yaml'))))
def test_shipped_scenarios_load(path):
    scenario = load_scenario(path)
    assert scenario.duration > 0 and scenario.events


@pytest.mark.parametrize('text, needle', [
    ('initial: {stiffness: -1}\nduration: 5\n', 'initial.stiffness'),
    ('initial: {stiffness: 56}\nduration: 5\nevents: [{at: 9, adaptation: true}]\n',
     'events[0].at'),
    ('initial: {stiffness: 56}\nduration: 5\nevents: [{at: 1, multisine: {components: '
     '[{amplitude_deg: 5, frequency: -1}]}}]\n', 'events[0].multisine: components[0].frequency'),
    ('initial: {stiffness: 56}\nduration: 5\nevents: [{at: 1, dance: true}]\n', 'needs'),
    ('[1, 2]\n', 'mapping'),
])
def test_bad_scenarios_are_refused_with_the_field(tmp_path, text, needle):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ConfigFileError) as error:
        load_scenario(path)
    assert needle in str(error.value)
