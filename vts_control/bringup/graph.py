"""
The node set and the topic edges that must be matched before the clock starts.

One table says which nodes make up the graph (executable, module, class) and which
publisher -> subscriber connections must exist; both bring-up modes read it.
"""

import importlib
from typing import NamedTuple, Tuple

from vts_control.nodes import topics


class NodeSpec(NamedTuple):
    """A node of the graph: its ROS name, console script and class path."""

    name: str
    executable: str
    module: str
    cls: str
    sim_time: bool        # runs on /clock in lock-step mode (only nodes that read their clock)

    def load(self):
        """Import and return the node class."""
        return getattr(importlib.import_module(self.module), self.cls)


class Edge(NamedTuple):
    """A topic (relative to the actuator's namespace) that needs a publisher and a subscriber."""

    topic: str
    publisher: str
    subscriber: str


NODES: Tuple[NodeSpec, ...] = (
    NodeSpec('vts_sim_node', 'vts_sim_node', 'vts_sim_node.node', 'VtsSimNode', False),
    NodeSpec('link_controller', 'link_controller', 'vts_control.nodes.link_controller',
             'LinkControllerNode', False),
    NodeSpec('tone_estimator', 'tone_estimator', 'vts_control.nodes.tone_estimator',
             'ToneEstimatorNode', False),
    NodeSpec('stiffness_controller', 'stiffness_controller',
             'vts_control.nodes.stiffness_controller', 'StiffnessControllerNode', False),
)
# The controllers and the estimator take their time from the stamps of the states they
# answer, so they need no /clock: in rclpy every node on sim time deserialises each /clock
# message and updates its clocks, about 45 us per node per step (`python bench/bench_sim.py`
# prints the graph both ways). Nodes that stamp by their clock (the recorder) run on it.

EDGES: Tuple[Edge, ...] = (
    Edge(topics.JOINT_STATES, 'vts_sim_node', 'link_controller'),
    Edge(topics.DRIVE_COMMAND, 'link_controller', 'vts_sim_node'),
    Edge(topics.BEARING_COMMAND, 'stiffness_controller', 'vts_sim_node'),
    Edge(topics.LINK_REFERENCE, 'link_controller', 'tone_estimator'),
    Edge(topics.DOMINANT_TONE, 'tone_estimator', 'stiffness_controller'),
)


def node_parameters(spec, lockstep, namespaces=(topics.DEFAULT_NAMESPACE,), index=0):
    """
    Parameters the bring-up sets on a node (on top of the parameter files).

    With several actuators in lock-step, the first actuator's simulator is the clock master
    and waits for the others (``lockstep.followers``); theirs follow its ``/clock``.
    """
    values = {'use_sim_time': bool(lockstep and spec.sim_time)}
    if spec.name == 'vts_sim_node':
        values = {'mode': 'lockstep' if lockstep else 'realtime', 'autostart': False}
        if lockstep and len(namespaces) > 1:
            if index == 0:
                values['lockstep.followers'] = list(namespaces[1:])
            else:
                values['lockstep.clock_master'] = False
    return values


def required_topics(namespaces=(topics.DEFAULT_NAMESPACE,), edges=EDGES, lockstep=False):
    """Return the fully qualified topics that need a publisher and a subscriber."""
    names = [topics.resolve(ns, edge.topic) for ns in namespaces for edge in edges]
    if lockstep and len(namespaces) > 1:       # the clock master and its followers
        names += [topics.CLOCK] + [topics.resolve(ns, topics.LOCKSTEP_READY)
                                   for ns in namespaces[1:]]
    return names


def unmatched_edges(node, namespaces=(topics.DEFAULT_NAMESPACE,), edges=EDGES, lockstep=False):
    """Return the topics ``node``'s view of the graph does not show connected yet."""
    return [topic for topic in required_topics(namespaces, edges, lockstep)
            if node.count_publishers(topic) == 0 or node.count_subscribers(topic) == 0]
