"""
Scenarios: a run of the paper described as data (``config/scenarios/*.yaml``).

A scenario has a duration and one or more actuators, each with an initial stiffness and
timed events: a multisine/stop document (sent to its ``trajectory/multisine``) or switching
its adaptation on/off. A file with ``initial`` and ``events`` at the top describes one
actuator in the default namespace; ``actuators: {NS: {initial: ..., events: [...]}}``
describes several, each in its namespace. Loading validates everything up front (each
multisine with the controller's own rules), so a bad file is refused with the field before
anything runs.
"""

from dataclasses import dataclass
import json
import math
import os
import re
from typing import Optional, Tuple

from vts_control.core.errors import ConfigFileError
from vts_control.core.parameters import read_yaml
from vts_control.core.trajectory_commands import CommandRejected, parse_multisine

DEFAULT_NAMESPACE = '/vts'
_NAMESPACE = re.compile(r'(/[A-Za-z_][A-Za-z0-9_]*)+')


@dataclass(frozen=True)
class ScenarioEvent:
    """At sim time ``at`` (s): send ``multisine`` (a JSON document) or set ``adaptation``."""

    at: float
    namespace: str = DEFAULT_NAMESPACE
    multisine: Optional[str] = None
    adaptation: Optional[bool] = None


@dataclass(frozen=True)
class Actuator:
    """One actuator of a scenario: its namespace and initial stiffness (N*m/rad)."""

    namespace: str
    initial_stiffness: float


@dataclass(frozen=True)
class Scenario:
    """A validated scenario; ``events`` of every actuator in time order."""

    name: str
    description: str
    actuators: Tuple[Actuator, ...]
    duration: float
    events: Tuple[ScenarioEvent, ...]

    @property
    def initial_stiffness(self):
        """Return the initial stiffness of the first actuator (N*m/rad)."""
        return self.actuators[0].initial_stiffness

    @property
    def namespaces(self):
        """Return the actuators' namespaces, in file order."""
        return tuple(a.namespace for a in self.actuators)


def _positive(where, field, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
            value) or value <= 0:
        raise ConfigFileError(f'{where}: {field} = {value!r} must be a number > 0')
    return float(value)


def _events(where, entries, namespace, duration):
    events = []
    for i, entry in enumerate(entries or []):
        field = f'{where}: events[{i}]'
        at = entry.get('at') if isinstance(entry, dict) else None
        if isinstance(at, bool) or not isinstance(at, (int, float)) or not 0 <= at <= duration:
            raise ConfigFileError(f'{field}.at = {at!r} must be within [0, {duration:g}] s')
        if 'multisine' in entry:
            text = json.dumps(entry['multisine'])
            try:
                parse_multisine(text)
            except CommandRejected as error:
                raise ConfigFileError(f'{field}.multisine: {error}') from None
            events.append(ScenarioEvent(float(at), namespace, multisine=text))
        elif isinstance(entry.get('adaptation'), bool):
            events.append(ScenarioEvent(float(at), namespace, adaptation=entry['adaptation']))
        else:
            raise ConfigFileError(f'{field}: needs multisine: {{...}} or adaptation: true/false')
    if [e.at for e in events] != sorted(e.at for e in events):
        raise ConfigFileError(f'{where}: events must be in time order')
    return events


def load_scenario(path):
    """Read and validate a scenario YAML file."""
    where = os.fspath(path)
    document = read_yaml(where, 'scenario')
    if not isinstance(document, dict):
        raise ConfigFileError(f'{where}: a scenario must be a mapping')
    duration = _positive(where, 'duration', document.get('duration'))
    sections = document.get('actuators')
    if sections is None:
        sections = {DEFAULT_NAMESPACE: document}
    if not isinstance(sections, dict) or not sections:
        raise ConfigFileError(f'{where}: actuators must map namespaces to their settings')
    actuators, events = [], []
    for namespace, section in sections.items():
        if not isinstance(namespace, str) or not _NAMESPACE.fullmatch(namespace):
            raise ConfigFileError(f'{where}: actuator namespace {namespace!r} is not a ROS '
                                  f'namespace like /a')
        label = where if sections is document else f'{where}: actuators.{namespace}'
        if not isinstance(section, dict):
            raise ConfigFileError(f'{label}: must be a mapping')
        initial = section.get('initial')
        stiffness = initial.get('stiffness') if isinstance(initial, dict) else None
        actuators.append(Actuator(namespace, _positive(label, 'initial.stiffness', stiffness)))
        events += _events(label, section.get('events'), namespace, duration)
    return Scenario(str(document.get('name', os.path.basename(where))),
                    str(document.get('description', '')).strip(), tuple(actuators), duration,
                    tuple(sorted(events, key=lambda e: e.at)))
