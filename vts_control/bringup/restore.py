"""
Restarts that restore: what ``vts up`` gives back to a node it restarted.

- its run-time parameters: every change seen on ``/parameter_events`` for that node (the
  stiffness controller's ``enabled``, live gains, ...) is passed to the new process;
- a restarted simulator is started again (``~/start``);
- a restarted link controller gets the last trajectory it had accepted (it echoes each
  accepted command, with absolute start times: a multisine document or a stop on
  ``~/accepted``, a sampled trajectory on ``~/accepted_trajectory``; the newer one counts),
  in a file named by its ``resume_file`` parameter (:mod:`vts_control.nodes.resume`), so it
  has it at its first state: it rejoins it if the link is still on it, blends into it from
  the measured motion if not, and holds where there was none; it says which on ``~/status``.

A killed process stays in the DDS graph until its lease runs out, so edge counts cannot
tell the new instance from the ghost of the old one: the restorer waits until an endpoint
with a new GID appears on the node's ``~/status`` (and, before it resends a trajectory, on
the command topic) before it acts.
"""

import json
import os
import shutil
import tempfile
import time

from rcl_interfaces.msg import ParameterEvent
from rclpy.parameter import parameter_value_to_python
from rclpy.serialization import deserialize_message
from std_msgs.msg import String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory
from vts_control.nodes import topics
from vts_control.nodes.intake_worker import LATCHED
from vts_control.nodes.resume import HOLD, ResumeError, write_resume

RETRY_S = 1.0          # s, a ~/start call not answered by then is sent again


def _hold_reason(data):
    """Return why, if the CDR bytes of an ``~/accepted`` String are a hold echo (else None)."""
    try:
        document = json.loads(deserialize_message(data, String).data)
    except (ValueError, TypeError):
        return None
    return str(document[HOLD]) if isinstance(document, dict) and HOLD in document else None


def _gids(infos):
    return {bytes(info.endpoint_gid) for info in infos}


class RestartRestorer:
    """Remember run-time state of the nodes; restore it after a restart."""

    def __init__(self, node, namespaces, log):
        """Listen to /parameter_events and to each link controller's ``~/accepted``."""
        self.node, self.log = node, log
        self.parameters = {}          # fully qualified node name -> {parameter: value}
        self.accepted = {}            # namespace -> (topic, CDR bytes) of the last accepted
        self.holding = {}             # namespace -> why its controller said it holds
        self.publishers = {}          # (namespace, topic) -> publisher
        self.known = {}               # name -> endpoint GIDs of the instance that died
        self.calls = {}               # name -> (pending ~/start call, monotonic time sent)
        self.clients = {}             # name -> the ~/start client of that call
        self.resume_files = {}        # name -> the resume file a restarted controller got
        self.directory = None         # where the resume files are (made at the first one)
        node.create_subscription(ParameterEvent, '/parameter_events', self.on_event, 100)
        for namespace in namespaces:
            controller = topics.resolve(namespace, 'link_controller')
            for echo, kind, topic in (('accepted', String, topics.MULTISINE),
                                      ('accepted_trajectory', JointTrajectory,
                                       topics.TRAJECTORY)):
                # kept as bytes: a 10,000-point trajectory deserialized is 60,000 objects
                # that every pass of the garbage collector walks (this process may carry the
                # 1 kHz path: composed mode)
                node.create_subscription(
                    kind, f'{controller}/{echo}',
                    lambda data, ns=namespace, to=topic: self.on_echo(ns, to, data),
                    LATCHED, raw=True)
                self.publishers[namespace, topic] = node.create_publisher(
                    kind, topics.resolve(namespace, topic), 10)

    def on_echo(self, namespace, topic, data):
        """
        Keep a controller's last accepted command, or forget it once it says it holds.

        A fault, a reset or restarted states end the command (``{"hold": ...}`` on
        ``~/accepted``): a controller restarted after one of them comes back holding, not
        running the command that faulted.
        """
        why = _hold_reason(data) if topic == topics.MULTISINE else None
        if why is not None:
            self.accepted.pop(namespace, None)
            self.holding[namespace] = why
        else:
            self.accepted[namespace] = (topic, data)
            self.holding.pop(namespace, None)

    def on_event(self, event):
        """Remember run-time parameter changes, by node."""
        values = self.parameters.setdefault(event.node, {})
        for parameter in event.changed_parameters:
            values[parameter.name] = parameter_value_to_python(parameter.value)

    def remembered(self, name):
        """Return the run-time parameters of the node ``name`` (and its resume file)."""
        values = dict(self.parameters.get(name, {}))
        if name in self.resume_files:
            values['resume_file'] = self.resume_files[name]
        return values

    def restarting(self, name):
        """Note the endpoints of the instance of ``name`` that died; write its resume file."""
        node = self.node
        namespace = name.rpartition('/')[0] or '/'
        self.resume_files.pop(name, None)
        if name.endswith('/link_controller') and namespace in self.accepted:
            if self.directory is None:
                self.directory = tempfile.mkdtemp(prefix='vts_up_resume_')
            path = os.path.join(self.directory, name.strip('/').replace('/', '.') + '.cdr')
            try:
                write_resume(path, *self.accepted[namespace])
                self.resume_files[name] = path
            except (OSError, ResumeError) as error:     # then it is resent on the topic
                self.log(f'{name}: cannot write {path} ({error}); resending instead')
        self.known[name] = (_gids(node.get_publishers_info_by_topic(f'{name}/status')), {
            topic: _gids(node.get_subscriptions_info_by_topic(topics.resolve(namespace, topic)))
            for topic in (topics.MULTISINE, topics.TRAJECTORY)})

    def _new_instance(self, name):
        old = self.known.get(name, (set(), {}))[0]
        return bool(_gids(self.node.get_publishers_info_by_topic(f'{name}/status')) - old)

    def restore(self, name):
        """Bring the restarted node ``name`` back; return True once it is done."""
        if not self._new_instance(name):
            return False
        namespace, _, node_name = name.rpartition('/')
        namespace = namespace or '/'
        if node_name == 'vts_sim_node':
            return self._start(name)
        if node_name == 'link_controller':
            return self._resend(name, namespace)
        return True

    def _start(self, name):
        # One client per restart: a new client each poll would never finish its discovery.
        # The killed sim's ghost ~/start server makes the client look ready before the new
        # one has matched, and a request the ghost takes is never answered: so a call not
        # answered within RETRY_S is sent again (~/start is idempotent).
        if name not in self.clients:
            self.clients[name] = self.node.create_client(Trigger, f'{name}/start')
        client, now = self.clients[name], time.monotonic()
        call, sent = self.calls.get(name, (None, 0.0))
        if call is not None and not call.done() and now - sent > RETRY_S:
            client.remove_pending_request(call)
            self.log(f'{name}: ~/start not answered within {RETRY_S:g} s; asking again')
            call = None
        if call is None:
            if not client.service_is_ready():
                return False
            call = client.call_async(Trigger.Request())
            self.calls[name] = call, now
        if not call.done():
            return False
        del self.calls[name]
        self.node.destroy_client(self.clients.pop(name))
        self.log(f'{name}: clock started again')
        return True

    def close(self):
        """Remove the resume files."""
        if self.directory is not None:
            shutil.rmtree(self.directory, ignore_errors=True)

    def _resend(self, name, namespace):
        if namespace not in self.accepted:
            why = self.holding.get(namespace, 'no trajectory had been accepted')
            self.log(f'{name}: {why}; it holds')
            return True
        topic, message = self.accepted[namespace]
        kind = 'sampled trajectory' if topic == topics.TRAJECTORY else 'trajectory'
        if name in self.resume_files:
            self.log(f'{name}: handed the last accepted {kind} over at its start')
            return True
        old = self.known.get(name, (set(), {}))[1].get(topic, set())
        if not _gids(self.node.get_subscriptions_info_by_topic(
                topics.resolve(namespace, topic))) - old:
            return False
        self.publishers[namespace, topic].publish(message)
        self.log(f'{name}: resent the last accepted {kind}')
        return True
