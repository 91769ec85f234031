"""
``vts demo``: the main job. A scenario run composed in lock-step, recorded and analysed.

The default scenario (``config/scenarios/figure9_10.yaml``) is the paper's Figure 9 run then
Figure 10: the link starts detuned at K_s = 56.3 N*m/rad and tracks 5 deg at 1.6 Hz;
adaptation is switched on at 13.6 s; at 20 s the trajectory blends into the dual sine 5 deg at
1.6 Hz + 2.5 deg at 0.8 Hz; the run ends at 30 s. A scenario may hold several actuators
(``config/scenarios/two_actuators.yaml``): each runs in its namespace, one lock-step clock
steps them all, one bag records them all. The bag is then analysed from its measured data
(``vts energy``) and a report with figures is written (:mod:`vts_control.cli.demo_report`).
"""

import os
import time

from vts_control.cli.common import output_dir, UsageError
from vts_control.nodes import topics

DEFAULT_SCENARIO = 'scenarios/figure9_10.yaml'


def add_parser(subparsers):
    """Register ``vts demo``."""
    parser = subparsers.add_parser(
        'demo', help='run the closed-loop demo: adaptation to antiresonance, recorded, analysed',
        description=__doc__.split('\n\n')[1])
    parser.add_argument('--out', default='demo_out', help='output directory (demo_out)')
    parser.add_argument('--scenario', default=None, metavar='FILE',
                        help='scenario YAML (default: config/scenarios/figure9_10.yaml)')
    parser.add_argument('--params', default=None, metavar='FILE',
                        help='ROS parameter file for every node (e.g. the latency model, '
                             'lockstep.command_delay)')
    parser.set_defaults(run=run)
    return parser


class Driver:
    """Applies a scenario's events to the running graph at exact steps of sim time."""

    def __init__(self, graph, scenario, log):
        """Create the driver node, one command publisher and enable client per actuator."""
        import rclpy
        from std_msgs.msg import String
        from std_srvs.srv import SetBool
        self.graph, self.scenario, self.log = graph, scenario, log
        self.node = rclpy.create_node('vts_demo', context=graph.context)
        graph.add_side_node(self.node)
        self.answers = []
        self.publishers, self.clients = {}, {}
        for namespace in scenario.namespaces:
            # created before the start gate, so that the recorder has them matched
            self.publishers[namespace] = self.node.create_publisher(
                String, topics.resolve(namespace, topics.MULTISINE), 10)
            self.clients[namespace] = self.node.create_client(
                SetBool, topics.private(namespace, 'stiffness_controller', 'enable'))
            self.node.create_subscription(
                String, topics.private(namespace, 'link_controller', 'status'),
                lambda msg, ns=namespace: self.answers.append((ns, msg.data)), 10)
        self.sim = graph.nodes['vts_sim_node']           # the clock master

    def wait_for(self, condition, timeout):
        """Run the graph until ``condition()`` holds (checked every 20 ms of wall time)."""
        from rclpy.task import Future
        from vts_control.nodes.runner import spin_until
        done = Future()
        timer = self.node.create_timer(0.02, lambda: condition() and not done.done()
                                       and done.set_result(True))
        spin_until(self.graph.executor, done, timeout)
        self.node.destroy_timer(timer)
        return done.done()

    def reach(self, seconds, started):
        """Run until the clock master holds at ``seconds`` of sim time, with progress."""
        from rclpy.parameter import Parameter
        last = [0.0]

        def report():
            now = self.sim.step * self.sim.period
            if now - last[0] >= 2.0:
                last[0] = now
                self.log(f'  sim time {now:5.1f} s / {self.scenario.duration:g} s  '
                         f'({time.monotonic() - started:5.1f} s wall)')
        progress = self.node.create_timer(0.2, report)
        self.sim.set_parameters([Parameter('lockstep.pause_at', value=float(seconds))])
        if not self.wait_for(lambda: self.sim.paused and self.sim.answered(), 600.0):
            raise UsageError(f'the graph did not reach {seconds:g} s of sim time')
        self.node.destroy_timer(progress)

    def apply(self, event):
        """Send an event's command (and wait for its answer) or switch the adaptation."""
        from std_msgs.msg import String
        from std_srvs.srv import SetBool
        from vts_control.nodes.runner import spin_until
        ns, now = event.namespace, f'{self.sim.step * self.sim.period:5.2f}'
        label = '' if len(self.scenario.namespaces) == 1 else f'{ns}: '
        if event.multisine is not None:
            count = len(self.answers)
            self.publishers[ns].publish(String(data=event.multisine))
            self.wait_for(lambda: any(n == ns for n, _ in self.answers[count:]), 10.0)
            answer = next((text for n, text in self.answers[count:] if n == ns), 'no answer')
            self.log(f'  t = {now} s: {label}{answer}')
        else:
            reply = self.clients[ns].call_async(SetBool.Request(data=event.adaptation))
            spin_until(self.graph.executor, reply, 10.0)
            switched = 'on' if event.adaptation else 'off'
            if not reply.done() or not reply.result().success:
                why = reply.result().message if reply.done() else 'no answer within 10 s'
                raise UsageError(f'{ns}: stiffness adaptation not switched {switched}: {why}')
            self.log(f'  t = {now} s: {label}stiffness adaptation {switched}')

    def play(self, started):
        """Hold the clock at each event, apply it while the graph stands still, run on."""
        from rclpy.task import Future
        from vts_control.nodes.runner import spin_until
        for event in self.scenario.events:
            self.reach(event.at, started)
            self.apply(event)
        self.reach(self.scenario.duration, started)
        spin_until(self.graph.executor, Future(), 0.3)    # the recorder takes the last ones


def run(args):
    """Run the scenario, record, analyse and report."""
    import rclpy
    from rclpy.parameter import Parameter
    from vts_control.bringup.composed import ComposedGraph
    from vts_control.cli.demo_report import report
    from vts_control.core.parameters import package_config_path
    from vts_control.core.scenario import load_scenario
    from vts_control.nodes.recorder import RecorderNode
    scenario = load_scenario(args.scenario or package_config_path(DEFAULT_SCENARIO))
    if args.params and not os.path.isfile(args.params):
        raise UsageError(f'parameter file {args.params!r} does not exist')
    out = output_dir(args.out)
    bag = os.path.join(out, 'bag')
    if os.path.exists(bag):
        raise UsageError(f'{bag} already exists: the demo never overwrites a bag; remove it or '
                         f'choose another --out')

    def log(text):
        print(text, flush=True)
    log(f'vts demo: scenario {scenario.name}: {scenario.description}')
    log(f'lock-step, composed, {", ".join(scenario.namespaces)}, recording to {bag}')
    started = time.monotonic()
    graph = ComposedGraph(lockstep=True, params_file=args.params, context=rclpy.Context(),
                          namespaces=scenario.namespaces,
                          overrides={topics.resolve(a.namespace, 'vts_sim_node'): {
                              'initial.bearing_position': graph_length(
                                  a.initial_stiffness, args.params)}
                              for a in scenario.actuators})
    recorder = RecorderNode(context=graph.context, namespace=scenario.namespaces[0],
                            parameter_overrides=[
                                Parameter('output', value=bag),
                                Parameter('use_sim_time', value=True),
                                Parameter('namespaces', value=list(scenario.namespaces))])
    graph.add_side_node(recorder)
    driver = Driver(graph, scenario, log)
    rate = 1.0 / driver.sim.period
    try:
        if graph.connect(ready=recorder.caught_up):
            raise UsageError('the node graph did not connect')
        graph.start_clock()
        driver.play(started)
    finally:
        recorder.destroy_node()
        driver.node.destroy_node()
        graph.close()
    log(f'run finished in {time.monotonic() - started:.1f} s wall; analysing {bag}')
    return report(bag, out, log, started, scenario, rate)


def graph_length(stiffness, params=None):
    """
    Return the bearing position (m) of a scenario's stiffness on the simulated rod, eq. (11).

    The rod of ``--params`` (its ``plant_rod``, as the simulator takes it), else the default
    file's; a stiffness the rod cannot give is refused with its range.
    """
    from vts_control.core.parameters import default_config_path, plant_rod
    rod = plant_rod(params or default_config_path())
    low = rod.torsional_rigidity / rod.max_bearing_position
    high = rod.torsional_rigidity / rod.min_bearing_position
    if not low <= stiffness <= high:
        raise UsageError(f'scenario initial stiffness {stiffness:g} N*m/rad is outside the '
                         f"simulated rod's range [{low:.4g}, {high:.4g}] N*m/rad")
    return rod.torsional_rigidity / stiffness
