"""
``vts demo``: the main job. The paper's Figure 9 run, then Figure 10, recorded and analysed.

The node set runs composed in lock-step with a recorder. Scenario (sim time): the link starts
detuned at K_s = 56.3 N*m/rad and tracks 5 deg at 1.6 Hz; adaptation is switched on at 13.6 s
(as in the paper's Figure 6); at 20 s the trajectory blends into the dual sine 5 deg at 1.6 Hz
+ 2.5 deg at 0.8 Hz (Figure 10, half amplitude); the run ends at 30 s. The bag is then
analysed from its measured data (``vts energy``) and a report with figures is written.
"""

import json
import os
import time

from vts_control.cli.common import output_dir, UsageError

ENABLE_AT, DUAL_AT, END_AT = 13.6, 20.0, 30.0
DETUNED = 56.3


def add_parser(subparsers):
    """Register ``vts demo``."""
    parser = subparsers.add_parser(
        'demo', help='run the closed-loop demo: adaptation to antiresonance, recorded, analysed',
        description=__doc__.split('\n\n')[1])
    parser.add_argument('--out', default='demo_out', help='output directory (demo_out)')
    parser.set_defaults(run=run)
    return parser


def _scenario(graph, driver, log):
    from rclpy.task import Future
    from std_msgs.msg import String
    from std_srvs.srv import SetBool
    from vts_control.nodes.runner import spin_until
    publisher = driver.create_publisher(String, '/vts/trajectory/multisine', 10)
    client = driver.create_client(SetBool, '/stiffness_controller/enable')
    answers = []
    driver.create_subscription(String, '/link_controller/status',
                               lambda msg: answers.append(msg.data), 10)
    sim = graph.nodes['vts_sim_node']
    started = time.monotonic()

    def reach(seconds):
        done = Future()
        timer = driver.create_timer(0.05, lambda: sim.step * 1e-3 >= seconds
                                    and not done.done() and done.set_result(True))
        last = [0.0]

        def report():
            now = sim.step * 1e-3
            if now - last[0] >= 2.0:
                last[0] = now
                log(f'  sim time {now:5.1f} s / {END_AT:g} s  ({time.monotonic() - started:5.1f} '
                    f's wall)')
        progress = driver.create_timer(0.2, report)
        spin_until(graph.executor, done, 300.0)
        driver.destroy_timer(timer)
        driver.destroy_timer(progress)

    def send(document):
        count = len(answers)
        publisher.publish(String(data=json.dumps(document)))
        wait = Future()
        check = driver.create_timer(0.01, lambda: len(answers) > count and not wait.done()
                                    and wait.set_result(True))
        spin_until(graph.executor, wait, 10.0)
        driver.destroy_timer(check)
        log(f'  t = {sim.step * 1e-3:5.2f} s: {answers[-1] if answers else "no answer"}')

    reach(0.05)
    send({'components': [{'amplitude_deg': 5, 'frequency': 1.6}], 'ramp': 1.0})
    reach(ENABLE_AT)
    reply = client.call_async(SetBool.Request(data=True))
    spin_until(graph.executor, reply, 10.0)
    log(f'  t = {sim.step * 1e-3:5.2f} s: stiffness adaptation on')
    reach(DUAL_AT)
    send({'components': [{'amplitude_deg': 5, 'frequency': 1.6},
                         {'amplitude_deg': 2.5, 'frequency': 0.8}], 'ramp': 1.0})
    reach(END_AT)


def run(args):
    """Run the scenario, record, analyse and report."""
    import rclpy
    from vts_control.bringup.composed import ComposedGraph
    from vts_control.nodes.recorder import RecorderNode
    from rclpy.parameter import Parameter

    out = output_dir(args.out)
    bag = os.path.join(out, 'bag')
    if os.path.exists(bag):
        raise UsageError(f'{bag} already exists: the demo never overwrites a bag; remove it or '
                         f'choose another --out')

    def log(text):
        print(text, flush=True)
    log(f'vts demo: Figure 9 (5 deg at 1.6 Hz, detuned K_s = {DETUNED} N*m/rad, adaptation at '
        f'{ENABLE_AT} s) then Figure 10 (dual sine from {DUAL_AT} s), lock-step, recording to '
        f'{bag}')
    started = time.monotonic()
    graph = ComposedGraph(lockstep=True, overrides={
        'vts_sim_node': {'initial.slider_position': 15.0 / DETUNED}}, context=rclpy.Context())
    recorder = RecorderNode(context=graph.context, parameter_overrides=[
        Parameter('output', value=bag), Parameter('use_sim_time', value=True)])
    graph.executor.add_node(recorder)
    driver = rclpy.create_node('vts_demo', context=graph.context)
    graph.executor.add_node(driver)
    try:
        if graph.connect():
            raise UsageError('the node graph did not connect')
        graph.start_clock()
        _scenario(graph, driver, log)
    finally:
        recorder.destroy_node()
        driver.destroy_node()
        graph.close()
    log(f'run finished in {time.monotonic() - started:.1f} s wall; analysing {bag}')
    return report(bag, out, log, started)


def report(bag, out, log, started):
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
    figure = plot_run(data, os.path.join(out, 'run.png'), 'vts demo: Figures 9 and 10')
    with open(os.path.join(out, 'energy.json'), 'w', encoding='utf-8') as stream:
        json.dump(report_dict(result), stream, indent=1, default=float)
    with open(os.path.join(out, 'report.md'), 'w', encoding='utf-8') as stream:
        stream.write('# vts demo\n\n')
        stream.write(f'Scenario: 5 deg at 1.6 Hz from a detuned start (K_s = {DETUNED} '
                     f'N*m/rad), stiffness adaptation switched on at {ENABLE_AT} s, dual sine '
                     f'(+ 2.5 deg at 0.8 Hz) from {DUAL_AT} s, end at {END_AT} s; lock-step, '
                     f'1 kHz. Energies from the measured data of `bag/` (vts energy), true '
                     f"values from the simulator's ground truth.\n\n```\n")
        stream.write('\n'.join(lines))
        stream.write(f'\n```\n\n![run]({os.path.basename(figure)})\n\nTotal time '
                     f'{time.monotonic() - started:.1f} s.\n')
    log(f'wrote {os.path.join(out, "report.md")}, {figure}, {os.path.join(out, "energy.json")}')
    return 0
