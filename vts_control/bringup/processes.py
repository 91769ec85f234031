"""
Multi-process bring-up: one process per node, as ``ros2 run`` would start them.

This process supervises: it starts each actuator's node executables in its namespace with
the parameter files and the bring-up's parameters, waits (with its own small monitor node)
until every edge of the graph is matched, then calls each simulator's ``~/start`` (the
lock-step clock master last). It reports a node that exits and restarts it when asked to
(:mod:`vts_control.bringup.restore` brings a restarted node back to where it was), forwards
SIGINT/SIGTERM to the children (by PID) and waits for them.
"""

import signal
import subprocess
import sys
import time

from vts_control.bringup.graph import node_parameters, NODES
from vts_control.nodes import topics

STOP_GRACE_S = 5.0


def param_args(values):
    """Return ``-p name:=value`` arguments for a {name: value} mapping."""
    args = []
    for name, value in values.items():
        if isinstance(value, bool):
            text = str(value).lower()
        elif isinstance(value, list):
            text = '[' + ','.join(f"'{v}'" if isinstance(v, str) else repr(v)
                                  for v in value) + ']'
        else:
            text = str(value)
        args += ['-p', f'{name}:={text}']
    return args


def node_command(spec, lockstep, params_files=(), namespace=topics.DEFAULT_NAMESPACE,
                 namespaces=None, extra=None):
    """Return the argv that starts one node (its module's ``main``, like its console script)."""
    namespaces = namespaces or (namespace,)
    command = [sys.executable, '-m', spec.module, '--ros-args', '-r', f'__node:={spec.name}',
               '-r', f'__ns:={namespace}']
    for path in params_files:
        if path:
            command += ['--params-file', path]
    values = {**node_parameters(spec, lockstep, namespaces, namespaces.index(namespace)),
              **(extra or {})}
    return command + param_args(values)


class Supervisor:
    """Start, watch and stop the node processes of every actuator."""

    def __init__(self, lockstep=True, params_file=None, restart=0, log=print,
                 namespaces=(topics.DEFAULT_NAMESPACE,), actuator_params=None, extra=None):
        """Remember how to start the nodes; nothing runs before :meth:`start`."""
        self.lockstep, self.params_file, self.restart_budget = lockstep, params_file, restart
        self.namespaces = tuple(topics.normalize_namespace(n) for n in namespaces)
        self.actuator_params = actuator_params or {}
        self.extra = extra or {}            # {fully qualified name: {parameter: value}}
        self.log = log
        self.children = {}                  # fully qualified name -> (namespace, spec, process)
        self.restarts = {}
        self.restarted = []                 # fully qualified names restarted, not yet restored
        self.preexec = {}                   # (namespace, node name) -> preexec_fn (real time)
        self.stopping = False

    def start(self):
        """Start one process per node of every actuator."""
        for namespace in self.namespaces:
            for spec in NODES:
                self._spawn(namespace, spec)

    def _spawn(self, namespace, spec, remembered=None):
        name = topics.resolve(namespace, spec.name)
        files = (self.params_file, self.actuator_params.get(namespace))
        extra = {**self.extra.get(name, {}), **(remembered or {})}
        process = subprocess.Popen(node_command(spec, self.lockstep, files, namespace,
                                                self.namespaces, extra),
                                   preexec_fn=self.preexec.get((namespace, spec.name)))
        self.children[name] = (namespace, spec, process)
        given = ', '.join(f'{k} = {v!r}' for k, v in (remembered or {}).items())
        self.log(f'started {name} (pid {process.pid})' + (f' with {given}' if given else ''))

    def check_children(self, remembered=lambda name: {}, restarting=lambda name: None):
        """
        Report nodes that exited; restart them within the budget. Return the dead ones.

        ``remembered(name)`` gives the run-time parameters a restarted node gets back;
        ``restarting(name)`` is told before the new process starts.
        """
        dead = []
        for name, (namespace, spec, process) in list(self.children.items()):
            code = process.poll()
            if code is None or self.stopping:
                continue
            self.log(f'node {name} (pid {process.pid}) exited with status {code}')
            used = self.restarts.get(name, 0)
            if used < self.restart_budget:
                self.restarts[name] = used + 1
                self.log(f'restarting {name} ({used + 1}/{self.restart_budget})')
                restarting(name)
                self._spawn(namespace, spec, remembered(name))
                self.restarted.append(name)
            else:
                del self.children[name]
                dead.append(name)
        return dead

    def stop(self):
        """SIGINT every child by PID, wait, then SIGTERM / SIGKILL what is left."""
        self.stopping = True
        for sig, grace in ((signal.SIGINT, STOP_GRACE_S), (signal.SIGTERM, 2.0),
                           (signal.SIGKILL, 2.0)):
            alive = [p for _, _, p in self.children.values() if p.poll() is None]
            if not alive:
                break
            for process in alive:
                process.send_signal(sig)
            deadline = time.monotonic() + grace
            for process in alive:
                try:
                    process.wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        return {name: p.returncode for name, (_, _, p) in self.children.items()}
