"""Trajectory command validation: property tests over valid and malformed documents."""

import json
import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vts_control.core.reference_generator import ReferenceGenerator
from vts_control.core.trajectory_commands import (
    CommandRejected, MultisineCommand, parse_multisine, StopCommand)

TONE = st.fixed_dictionaries({'amplitude_deg': st.floats(0.0, 8.0),
                              'frequency': st.floats(0.1, 3.0)},
                             optional={'phase_deg': st.floats(-180.0, 180.0)})
VALID = st.fixed_dictionaries(
    {'components': st.lists(TONE, min_size=1, max_size=3)},
    optional={'offset_deg': st.floats(-5.0, 5.0), 'ramp': st.floats(0.0, 5.0),
              'duration': st.none() | st.floats(0.5, 100.0)})

BAD_VALUES = {'frequency': st.sampled_from([0.0, -1.0, 25.0, float('nan'), 'fast', None]),
              'amplitude_deg': st.sampled_from([-1.0, float('inf'), '5', 90.0])}


@st.composite
def invalid(draw):
    """Return (document or text, the field the rejection must name)."""
    kind = draw(st.sampled_from(['tone', 'units', 'unknown', 'shape', 'text', 'ramp']))
    document = draw(VALID)
    if kind == 'tone':
        field = draw(st.sampled_from(sorted(BAD_VALUES)))
        document['components'][0][field] = draw(BAD_VALUES[field])
        return document, field.split('_')[0]
    if kind == 'units':
        document['components'][0]['amplitude'] = document['components'][0].pop('amplitude_deg')
        return document, 'amplitude'
    if kind == 'unknown':
        document['speed'] = 1.0
        return document, 'speed'
    if kind == 'shape':
        shape = draw(st.sampled_from([[], 5, 'x', {'components': []}]))
        return shape, 'components' if isinstance(shape, dict) else 'document'
    if kind == 'ramp':
        document['ramp'] = draw(st.sampled_from([-1.0, 100.0, float('nan')]))
        return document, 'ramp'
    return draw(st.sampled_from(['{not json', '', '   ', 'components: [', '[1, 2'])), ''


@settings(max_examples=500, deadline=None)
@given(VALID)
def test_every_valid_document_is_accepted(document):
    command = parse_multisine(json.dumps(document))
    assert isinstance(command, MultisineCommand)
    assert len(command.multisine.components) == len(document['components'])


@settings(max_examples=500, deadline=None)
@given(invalid())
def test_every_malformed_document_is_rejected_naming_the_field(case):
    document, field = case
    text = document if isinstance(document, str) else json.dumps(document)
    with pytest.raises(CommandRejected) as error:
        parse_multisine(text)
    assert field in str(error.value) or field == '' or 'document' in str(error.value)


def test_limits_name_the_value_and_the_limit():
    with pytest.raises(CommandRejected, match='joint limit 60 deg'):
        parse_multisine('{"components": [{"amplitude_deg": 70, "frequency": 0.5}]}')
    with pytest.raises(CommandRejected, match='velocity: peak'):
        parse_multisine('{"components": [{"amplitude_deg": 40, "frequency": 5}]}')
    assert isinstance(parse_multisine('stop: true'), StopCommand)


def test_transitions_are_continuous_up_to_the_4th_derivative():
    generator = ReferenceGenerator(default_ramp=1.0)
    generator.start((0.0, 0.0, 0.0, 0.0, 0.0), 0.0)
    generator.apply(parse_multisine('{"components": [{"amplitude_deg": 10, "frequency": 1.6}]}'),
                    1.0)
    generator.apply(parse_multisine('{"components": [{"amplitude_deg": 5, "frequency": 0.8}],'
                                    ' "ramp": 0.5}'), 3.3)
    values = np.array([generator.derivatives(t) for t in 1e-4 * np.arange(50000)])
    steps = np.abs(np.diff(values, axis=0))
    # no jump: over 0.1 ms no derivative moves by more than 5 % of its own range
    for k in range(5):
        scale = max(1.0, float(np.max(np.abs(values[:, k]))))
        assert steps[:, k].max() < 0.05 * scale, k
    assert math.isfinite(values[-1, 0])
