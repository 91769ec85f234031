"""Small message helpers shared by the nodes: stamps, JointState arrays, diagnostics."""

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

NANOSECONDS = 1_000_000_000

LEVELS = {'OK': DiagnosticStatus.OK, 'WARN': DiagnosticStatus.WARN,
          'ERROR': DiagnosticStatus.ERROR, 'STALE': DiagnosticStatus.STALE}


def stamp_from_ns(nanoseconds):
    """Return a builtin_interfaces/Time for an integer number of nanoseconds."""
    return Time(sec=int(nanoseconds // NANOSECONDS), nanosec=int(nanoseconds % NANOSECONDS))


def stamp_to_ns(stamp):
    """Return the integer nanoseconds of a builtin_interfaces/Time."""
    return stamp.sec * NANOSECONDS + stamp.nanosec


def diagnostic_status(name, hardware_id, level, message, values):
    """Build a DiagnosticStatus from a level name and a {key: value} mapping."""
    return DiagnosticStatus(
        level=LEVELS[level], name=name, hardware_id=hardware_id, message=message,
        values=[KeyValue(key=str(k), value=str(v)) for k, v in values.items()])
