"""
Restarts that restore: what ``vts up`` gives back to a node it restarted.

- its run-time parameters: every change seen on ``/parameter_events`` for that node (the
  stiffness controller's ``enabled``, live gains, ...) is passed to the new process;
- a restarted simulator is started again (``~/start``) once its edges are matched;
- a restarted link controller gets the last trajectory it had accepted (it echoes each
  accepted command on ``~/accepted``, with absolute start times) and blends into it from
  the measured motion, or holds where there was none; it says which on its ``~/status``.

The graph is reported whole again once every edge is matched after the restart.
"""

from rcl_interfaces.msg import ParameterEvent
from rclpy.parameter import parameter_value_to_python
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String
from std_srvs.srv import Trigger
from vts_control.nodes import topics

LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class RestartRestorer:
    """Remember run-time state of the nodes; restore it after a restart."""

    def __init__(self, node, namespaces, log):
        """Listen to /parameter_events and to each link controller's ``~/accepted``."""
        self.node, self.log = node, log
        self.parameters = {}          # fully qualified node name -> {parameter: value}
        self.accepted = {}            # namespace -> last accepted document (String data)
        self.publishers = {}
        node.create_subscription(ParameterEvent, '/parameter_events', self.on_event, 100)
        for namespace in namespaces:
            controller = topics.resolve(namespace, 'link_controller')
            node.create_subscription(
                String, f'{controller}/accepted',
                lambda msg, ns=namespace: self.accepted.__setitem__(ns, msg.data), LATCHED)
            self.publishers[namespace] = node.create_publisher(
                String, topics.resolve(namespace, topics.MULTISINE), 10)

    def on_event(self, event):
        """Remember run-time parameter changes, by node."""
        if not event.changed_parameters:
            return
        values = self.parameters.setdefault(event.node, {})
        for parameter in event.changed_parameters:
            values[parameter.name] = parameter_value_to_python(parameter.value)

    def remembered(self, name):
        """Return the run-time parameters of the node ``name`` (fully qualified)."""
        return dict(self.parameters.get(name, {}))

    def restore(self, name):
        """Bring the restarted node ``name`` back: start a simulator, resend a trajectory."""
        namespace, _, node_name = name.rpartition('/')
        namespace = namespace or '/'
        if node_name == 'vts_sim_node':
            client = self.node.create_client(Trigger, f'{name}/start')
            if client.service_is_ready():
                client.call_async(Trigger.Request())
                self.log(f'{name}: clock started again')
                return True
            return False
        if node_name == 'link_controller':
            document = self.accepted.get(namespace)
            if document is None:
                self.log(f'{name}: no trajectory had been accepted; it holds')
                return True
            publisher = self.publishers[namespace]
            if publisher.get_subscription_count() == 0:
                return False
            publisher.publish(String(data=document))
            self.log(f'{name}: resent the last accepted trajectory')
        return True
