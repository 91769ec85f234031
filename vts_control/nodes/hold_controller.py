"""
``hold_controller``: a minimal controller that holds drive and/or bearing positions.

A PD law per axis (parameter ``axes``) on the measured ``/vts/joint_states``; answers every
state with a ``/vts/drive/command`` and/or ``/vts/bearing/command`` stamped with that state's
time, so it keeps the lock-step clock going. In the graph it holds the counter bearing
until the stiffness controller exists; the link controller commands the drive.
"""

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import QoSProfile
from vts_control.nodes import topics
from vts_control.nodes.guard import CallbackGuard
from vts_control.nodes.messages import JointStatePublisher, subscribe_joint_states
from vts_control.nodes.ros_params import declare
from vts_control.nodes.runner import run_node

QOS = QoSProfile(depth=10)


class HoldController(Node):
    """PD hold of the drive angle (rad) and the bearing position (m)."""

    def __init__(self, **kwargs):
        """Declare gains and targets, wire the topics."""
        super().__init__('hold_controller', **kwargs)
        self.guard = CallbackGuard(self)
        self.gains = {
            'drive': (declare(self, 'drive.target', 0.0, 'drive angle to hold [rad]', False),
                      declare(self, 'drive.kp', 200.0, 'drive P gain [N*m/rad]', False),
                      declare(self, 'drive.kd', 20.0, 'drive D gain [N*m*s/rad]', False)),
            'bearing': (declare(self, 'bearing.target', 0.2, 'bearing position to hold [m]',
                                False),
                        declare(self, 'bearing.kp', 5000.0, 'bearing P gain [N/m]', False),
                        declare(self, 'bearing.kd', 200.0, 'bearing D gain [N*s/m]', False)),
        }
        axes = declare(self, 'axes', ['drive', 'bearing'], 'axes this node commands')
        unknown = [a for a in axes if a not in self.gains]
        if unknown:
            raise ValueError(f'parameter axes = {axes!r}: {unknown[0]!r} is not one of '
                             f'drive, bearing')
        self.gains = {a: g for a, g in self.gains.items() if a in axes}
        self.add_on_set_parameters_callback(self.guard.parameters(self.on_parameters))
        self.publishers_ = {axis: JointStatePublisher(self, topics.AXIS_COMMANDS[axis], [axis],
                                                      QOS)
                            for axis in self.gains}
        subscribe_joint_states(self, topics.JOINT_STATES, self.on_state, QOS)

    def on_state(self, msg):
        """Answer one state with one command per axis, stamped with the state's time."""
        index = {name: i for i, name in enumerate(msg.name)}
        for axis, (target, kp, kd) in self.gains.items():
            i = index.get(axis)
            if i is None:
                continue
            self.publishers_[axis].publish(
                msg.stamp_ns, effort=(kp * (target - msg.position[i]) - kd * msg.velocity[i],))

    def on_parameters(self, parameters):
        """Accept new targets and gains at run time."""
        for parameter in parameters:
            axis, _, field = parameter.name.partition('.')
            if axis in self.gains:
                values = dict(zip(('target', 'kp', 'kd'), self.gains[axis]))
                values[field] = float(parameter.value)
                self.gains[axis] = (values['target'], values['kp'], values['kd'])
        return SetParametersResult(successful=True)


def main(args=None):
    """Run the hold controller (``ros2 run vts_control hold_controller``)."""
    run_node(HoldController, args)


if __name__ == '__main__':
    main()
