"""
The node set and the topic edges that must be matched before the clock starts.

One table says which nodes make up the graph (executable, module, class) and which
publisher -> subscriber connections must exist; both bring-up modes read it.
"""

import importlib
from typing import NamedTuple, Tuple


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
    """A topic that needs at least one publisher and one subscriber."""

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
    Edge('/vts/joint_states', 'vts_sim_node', 'link_controller'),
    Edge('/vts/drive/command', 'link_controller', 'vts_sim_node'),
    Edge('/vts/bearing/command', 'stiffness_controller', 'vts_sim_node'),
    Edge('/vts/link_reference', 'link_controller', 'tone_estimator'),
    Edge('/vts/dominant_tone', 'tone_estimator', 'stiffness_controller'),
)


def node_parameters(spec, lockstep):
    """Parameters the bring-up sets on a node (on top of the parameter file)."""
    values = {'use_sim_time': bool(lockstep and spec.sim_time)}
    if spec.name == 'vts_sim_node':
        values = {'mode': 'lockstep' if lockstep else 'realtime', 'autostart': False}
    return values


def unmatched_edges(node, edges=EDGES):
    """Return the edges that ``node``'s view of the graph does not show connected yet."""
    return [edge for edge in edges
            if node.count_publishers(edge.topic) == 0 or node.count_subscribers(edge.topic) == 0]
