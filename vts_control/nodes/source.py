"""
One source per state topic: the consumer keeps its publisher and ignores a newcomer.

rclpy 7.1 cannot tell which publisher sent a message on an EventsExecutor (a callback that
asks for the MessageInfo fails with SystemError, and the info has no publisher GID), so the
source is told apart by what it sends:

- its stamps strictly increase; once its first states show stamps on an exact period grid
  (a simulator, or a driver stamping its tick), every later stamp must sit on that grid;
- its motion is continuous: within ``gap_limit`` of the previous state, each position must
  be where the previous position and velocity put it, within ``max_jump``.

A state that breaks a rule is not the source's: it is counted, reported and dropped. The
graph is watched too: a second publisher on the topic is reported on ``/diagnostics`` with
its node's name (:func:`publishers_line`). When the source falls silent for ``silence`` s
(it died, it restarts), the rules start afresh with the next state.
"""

import time

GRID_STATES = 100          # states that decide whether the stamps sit on an exact grid


class StateSource:
    """Accept or refuse states by the rules of the module docstring."""

    def __init__(self, gap_limit=0.005, max_jump=0.02, silence=0.5):
        """Rules: ``gap_limit`` s, ``max_jump`` rad, ``silence`` s of wall time."""
        self.gap_limit, self.max_jump, self.silence = gap_limit, max_jump, silence
        self.forget()
        self.refused = 0
        self.restarted = False       # the last accepted state began a new session

    def forget(self):
        """Start afresh: the next state defines the source."""
        self.last_stamp = self.last_state = None
        self.last_wall = None
        self.period = None           # the grid (ns) once it is proved exact, else None
        self.phase = None
        self.steps = []              # stamp differences seen while learning the grid
        self.learning = True

    def check(self, stamp_ns, measured):
        """Return '' if the state is the source's (and take it), else why it is refused."""
        wall = time.monotonic()
        previous = self.last_stamp
        if self.last_wall is not None and wall - self.last_wall > self.silence:
            self.forget()
        self.restarted = previous is not None and stamp_ns <= previous
        if self.last_stamp is not None:
            reason = self._refusal(stamp_ns, measured)
            if reason:
                self.refused += 1
                return reason
            self._learn(stamp_ns - self.last_stamp)
        self.last_stamp, self.last_state, self.last_wall = stamp_ns, measured, wall
        return ''

    def _refusal(self, stamp_ns, measured):
        if stamp_ns <= self.last_stamp:
            return (f'stamp {stamp_ns * 1e-9:.6f} s is not newer than the last state '
                    f'{self.last_stamp * 1e-9:.6f} s (a second publisher?)')
        if self.period is not None and (stamp_ns - self.phase) % self.period:
            return (f"stamp {stamp_ns * 1e-9:.9f} s is off the source's "
                    f'{self.period * 1e-6:g} ms grid (a second publisher?)')
        dt = (stamp_ns - self.last_stamp) * 1e-9
        if dt <= self.gap_limit:
            last = self.last_state
            for name, q, q0, v0 in (('link', measured.link, last.link, last.link_velocity),
                                    ('drive', measured.drive, last.drive,
                                     last.drive_velocity)):
                jump = abs(q - (q0 + v0 * dt))
                if jump > self.max_jump:
                    return (f'{name} position jumps {jump:.4f} rad in {dt * 1e3:.2f} ms, '
                            f'beyond {self.max_jump:g} rad (a second publisher?)')
        return ''

    def _learn(self, step_ns):
        if not self.learning:
            return
        self.steps.append(step_ns)
        if len(self.steps) < GRID_STATES:
            return
        self.learning = False
        period = min(self.steps)
        if period > 0 and all(step % period == 0 for step in self.steps):
            self.period, self.phase = period, self.last_stamp % period


def other_publishers(node, topic):
    """
    Return the publishers (node names) on ``topic`` if there is more than one, else [].

    Counted first: the endpoints' infos (QoS and all) are built, holding the GIL, only when
    there is more than one (0.5 ms at the median, up to 2.5 ms, twice a second in the
    simulator beside a composed graph's 1 kHz thread, measured).
    """
    if node.count_publishers(topic) <= 1:
        return []
    names = sorted(f'{info.node_namespace.rstrip("/")}/{info.node_name}'
                   for info in node.get_publishers_info_by_topic(topic))
    return names if len(names) > 1 else []


#: how long Fast DDS keeps a killed process's endpoints (its participants' default lease)
LEASE_S = 20.0


def publishers_line(topic, names, what):
    """
    Return the line that reports ``names`` (from :func:`other_publishers`) on ``topic``.

    ``what``: which of them is used. ``[]``: one publisher again. A name twice is most often
    a node restarted after a kill (``vts up --restart``): DDS keeps the dead process's
    endpoint until its lease runs out, and the line says so rather than cry intruder.
    """
    if not names:
        return f'one publisher on {topic} again'
    twice = sorted({name for name in names if names.count(name) > 1})
    line = f'more than one publisher on {topic}: {", ".join(names)}; {what}'
    if twice:
        line += (f' ({", ".join(twice)} twice: a restarted node, whose killed process DDS '
                 f'forgets within {LEASE_S:g} s, or two nodes of one name)')
    return line
