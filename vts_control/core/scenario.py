"""
Scenarios: a run of the paper described as data (``config/scenarios/*.yaml``).

A scenario has an initial stiffness, a duration and timed events: a multisine/stop document
(sent to ``/vts/trajectory/multisine``) or switching the adaptation on/off. Loading
validates everything up front (each multisine with the controller's own rules), so a bad
file is refused with the field before anything runs.
"""

from dataclasses import dataclass
import json
import math
import os
from typing import Optional, Tuple

from vts_control.core.errors import ConfigFileError
from vts_control.core.parameters import read_yaml
from vts_control.core.trajectory_commands import CommandRejected, parse_multisine


@dataclass(frozen=True)
class ScenarioEvent:
    """At sim time ``at`` (s): send ``multisine`` (a JSON document) or set ``adaptation``."""

    at: float
    multisine: Optional[str] = None
    adaptation: Optional[bool] = None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario."""

    name: str
    description: str
    initial_stiffness: float
    duration: float
    events: Tuple[ScenarioEvent, ...]


def load_scenario(path):
    """Read and validate a scenario YAML file."""
    where = os.fspath(path)
    document = read_yaml(where, 'scenario')
    if not isinstance(document, dict):
        raise ConfigFileError(f'{where}: a scenario must be a mapping')
    stiffness = document.get('initial', {}).get('stiffness')
    duration = document.get('duration')
    for field, value in (('initial.stiffness', stiffness), ('duration', duration)):
        if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ConfigFileError(f'{where}: {field} = {value!r} must be a number > 0')
    events = []
    for i, entry in enumerate(document.get('events') or []):
        field = f'{where}: events[{i}]'
        at = entry.get('at') if isinstance(entry, dict) else None
        if not isinstance(at, (int, float)) or not 0 <= at <= duration:
            raise ConfigFileError(f'{field}.at = {at!r} must be within [0, {duration:g}] s')
        if 'multisine' in entry:
            text = json.dumps(entry['multisine'])
            try:
                parse_multisine(text)
            except CommandRejected as error:
                raise ConfigFileError(f'{field}.multisine: {error}') from None
            events.append(ScenarioEvent(float(at), multisine=text))
        elif isinstance(entry.get('adaptation'), bool):
            events.append(ScenarioEvent(float(at), adaptation=entry['adaptation']))
        else:
            raise ConfigFileError(f'{field}: needs multisine: {{...}} or adaptation: true/false')
    if [e.at for e in events] != sorted(e.at for e in events):
        raise ConfigFileError(f'{where}: events must be in time order')
    return Scenario(str(document.get('name', os.path.basename(where))),
                    str(document.get('description', '')).strip(), float(stiffness),
                    float(duration), tuple(events))
