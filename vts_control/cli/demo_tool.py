"""
``vts demo``: the main job. A scenario run composed in lock-step, recorded and analysed.

The default scenario (``config/scenarios/figure9_10.yaml``) is the paper's Figure 9 run then
Figure 10: the link starts detuned at K_s = 56.3 N*m/rad and tracks 5 deg at 1.6 Hz;
adaptation is switched on at 13.6 s; at 20 s the trajectory blends into the dual sine 5 deg at
1.6 Hz + 2.5 deg at 0.8 Hz; the run ends at 30 s. The bag is then analysed from its measured
data (``vts energy``) and a report with figures is written.
"""

import json
import os
import time

from vts_control.cli.common import output_dir, UsageError
from vts_control.nodes import topics
from vts_control.nodes.topics import DEFAULT_NAMESPACE as NAMESPACE

DEFAULT_SCENARIO = 'scenarios/figure9_10.yaml'


def add_parser(subparsers):
    """Register ``vts demo``."""
    parser = subparsers.add_parser(
        'demo', help='run the closed-loop demo: adaptation to antiresonance, recorded, analysed',
        description=__doc__.split('\n\n')[1])
    parser.add_argument('--out', default='demo_out', help='output directory (demo_out)')
    parser.add_argument('--scenario', default=None, metavar='FILE',
                        help='scenario YAML (default: config/scenarios/figure9_10.yaml)')
    parser.set_defaults(run=run)
    return parser


def _play(scenario, graph, driver, publisher, log):
    """
    Play the scenario's events against the running graph at exact steps of sim time.

    The simulator holds its clock at each event (``lockstep.pause_at``); the event is
    applied and answered while the graph stands still, then the clock runs on to the next
    one. So every event lands on the same step and a run repeats bit for bit.
    """
    from rclpy.parameter import Parameter
    from rclpy.task import Future
    from std_msgs.msg import String
    from std_srvs.srv import SetBool
    from vts_control.nodes.runner import spin_until
    client = driver.create_client(
        SetBool, topics.private(NAMESPACE, 'stiffness_controller', 'enable'))
    answers = []
    driver.create_subscription(String, topics.private(NAMESPACE, 'link_controller', 'status'),
                               lambda msg: answers.append(msg.data), 10)
    sim = graph.nodes['vts_sim_node']
    started = time.monotonic()

    def wait_for(condition, timeout):
        done = Future()
        timer = driver.create_timer(0.02, lambda: condition() and not done.done()
                                    and done.set_result(True))
        spin_until(graph.executor, done, timeout)
        driver.destroy_timer(timer)
        return done.done()

    def reach(seconds):
        last = [0.0]

        def report():
            now = sim.step * 1e-3
            if now - last[0] >= 2.0:
                last[0] = now
                log(f'  sim time {now:5.1f} s / {scenario.duration:g} s  '
                    f'({time.monotonic() - started:5.1f} s wall)')
        progress = driver.create_timer(0.2, report)
        sim.set_parameters([Parameter('lockstep.pause_at', value=float(seconds))])
        if not wait_for(lambda: sim.paused and sim.answered(), 600.0):
            raise UsageError(f'the graph did not reach {seconds:g} s of sim time')
        driver.destroy_timer(progress)

    for event in scenario.events:
        reach(event.at)
        if event.multisine is not None:
            count = len(answers)
            publisher.publish(String(data=event.multisine))
            wait_for(lambda: len(answers) > count, 10.0)
            log(f'  t = {sim.step * 1e-3:5.2f} s: {answers[-1] if answers else "no answer"}')
        else:
            reply = client.call_async(SetBool.Request(data=event.adaptation))
            spin_until(graph.executor, reply, 10.0)
            log(f'  t = {sim.step * 1e-3:5.2f} s: stiffness adaptation '
                f'{"on" if event.adaptation else "off"}')
    reach(scenario.duration)
    spin_until(graph.executor, Future(), 0.3)      # the recorder takes the last messages


def run(args):
    """Run the scenario, record, analyse and report."""
    import rclpy
    from vts_control.bringup.composed import ComposedGraph
    from rclpy.parameter import Parameter
    from std_msgs.msg import String
    from vts_control.nodes.recorder import RecorderNode

    from vts_control.core.parameters import package_config_path
    from vts_control.core.scenario import load_scenario
    scenario = load_scenario(args.scenario or package_config_path(DEFAULT_SCENARIO))
    out = output_dir(args.out)
    bag = os.path.join(out, 'bag')
    if os.path.exists(bag):
        raise UsageError(f'{bag} already exists: the demo never overwrites a bag; remove it or '
                         f'choose another --out')

    def log(text):
        print(text, flush=True)
    log(f'vts demo: scenario {scenario.name}: {scenario.description}')
    log(f'lock-step, composed, recording to {bag}')
    started = time.monotonic()
    graph = ComposedGraph(lockstep=True, overrides={
        'vts_sim_node': {'initial.slider_position': graph_length(scenario.initial_stiffness)}},
        context=rclpy.Context())
    recorder = RecorderNode(context=graph.context, namespace=NAMESPACE, parameter_overrides=[
        Parameter('output', value=bag), Parameter('use_sim_time', value=True)])
    graph.executor.add_node(recorder)
    driver = rclpy.create_node('vts_demo', context=graph.context)
    graph.executor.add_node(driver)
    # created before the start gate, so that the recorder has it matched
    publisher = driver.create_publisher(String, topics.resolve(NAMESPACE, topics.MULTISINE),
                                        10)
    try:
        if graph.connect(ready=recorder.caught_up):
            raise UsageError('the node graph did not connect')
        graph.start_clock()
        _play(scenario, graph, driver, publisher, log)
    finally:
        recorder.destroy_node()
        driver.destroy_node()
        graph.close()
    log(f'run finished in {time.monotonic() - started:.1f} s wall; analysing {bag}')
    return report(bag, out, log, started, scenario)


def graph_length(stiffness):
    """Slider position (m) for a stiffness with the configured rod map, eq. (11)."""
    from vts_control.core.parameters import default_config_path, load_config
    return load_config(default_config_path()).rod.torsional_rigidity / stiffness


def report(bag, out, log, started, scenario):
    """Analyse the bag, write figures and report.md, print the before/after table."""
    from vts_control.analysis.bag_energy import analyse
    from vts_control.analysis.figures import plot_run
    from vts_control.bag.reader import read_joint_topics
    from vts_control.cli.energy_tool import format_summary, report_dict
    data = read_joint_topics(bag)
    result = analyse(data)
    lines = format_summary(result)
    for line in lines:
        log(line)
    figure = plot_run(data, os.path.join(out, 'run.png'), f'vts demo: {scenario.name}')
    with open(os.path.join(out, 'energy.json'), 'w', encoding='utf-8') as stream:
        json.dump(report_dict(result), stream, indent=1, default=float)
    with open(os.path.join(out, 'report.md'), 'w', encoding='utf-8') as stream:
        stream.write('# vts demo\n\n')
        stream.write(f'Scenario `{scenario.name}`: {scenario.description} Initial stiffness '
                     f'{scenario.initial_stiffness:g} N*m/rad, {scenario.duration:g} s, '
                     f'lock-step at 1 kHz. Energies from the measured data of `bag/` '
                     f"(vts energy), true values from the simulator's ground truth.\n\n```\n")
        stream.write('\n'.join(lines))
        stream.write(f'\n```\n\n![run]({os.path.basename(figure)})\n\nTotal time '
                     f'{time.monotonic() - started:.1f} s.\n')
    log(f'wrote {os.path.join(out, "report.md")}, {figure}, {os.path.join(out, "energy.json")}')
    return 0
