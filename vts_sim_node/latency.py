"""
When a command takes effect: the command-latency model of the simulated driver (no rclpy).

A hardware driver samples its encoders at t_k, publishes state k and, at each of its ticks,
applies the newest command it holds. A command computed from state k (stamped t_k) that
arrives within the period is applied from t_(k+1) on: one period after the sample it
answers. Real time on these machines sees 0.3 ms (p50) to ~2 ms (p99) per hop, so this
one-period delay is the normal case.

:class:`CommandSchedule` holds commands with the time they take effect and splits a control
period into runs of physics sub-steps with a constant command (zero-order hold):

- lock-step: a command stamped t takes effect at ``t + delay`` (``lockstep.command_delay``,
  default one period), resolved to the physics sub-step;
- real time: at the tick when the sim latches it (``push`` with that tick's time).

Delay 0 is the old lock-step behaviour (command k acts over [t_k, t_(k+1)]): it promises
more than real time can give.
"""

from typing import List, Tuple


class CommandSchedule:
    """Commands with their effect times; :meth:`runs` gives the held value per sub-step run."""

    def __init__(self, initial=0.0):
        """Start with ``initial`` in force from the beginning of time."""
        self.in_force = float(initial)
        self.pending: List[Tuple[float, float]] = []     # (effect time s, value), sorted

    def push(self, effect_time, value):
        """
        Schedule ``value`` from ``effect_time`` (s) on.

        A newer command supersedes every pending one that would take effect at or after it
        (the driver applies the newest command it holds).
        """
        pending = self.pending
        while pending and pending[-1][0] >= effect_time:
            pending.pop()
        pending.append((float(effect_time), float(value)))

    def runs(self, start, substeps, substep):
        """
        Split ``substeps`` physics steps of ``substep`` s from ``start`` into constant runs.

        Return ``[(count, value), ...]`` (counts add up to ``substeps``) and retire the
        commands that took effect. A command takes effect at the first sub-step whose start
        time is not earlier than its effect time (within 1e-9 of a sub-step).
        """
        out, done = [], 0
        pending = self.pending
        tolerance = 1e-9 * substep
        while done < substeps:
            if pending and pending[0][0] <= start + done * substep + tolerance:
                self.in_force = pending.pop(0)[1]
                continue
            if pending:
                first = int(-(-(pending[0][0] - start - tolerance) // substep))
                count = min(substeps, max(first, done + 1)) - done
            else:
                count = substeps - done
            if out and out[-1][1] == self.in_force:
                out[-1] = (out[-1][0] + count, self.in_force)
            else:
                out.append((count, self.in_force))
            done += count
        return out

    def newest(self):
        """Return the value of the newest command (pending or in force)."""
        return self.pending[-1][1] if self.pending else self.in_force
