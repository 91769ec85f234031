"""The report of ``vts demo``: energies from the bag's measured data, figures, report.md."""

import json
import os
import time


def report(bag, out, log, started, scenario, rate=1000.0):
    """Analyse every actuator of the bag, write figures, energy.json and report.md."""
    from vts_control.analysis.bag_energy import analyse
    from vts_control.analysis.figures import plot_run
    from vts_control.bag.reader import read_joint_topics
    from vts_control.cli.common import UsageError
    from vts_control.cli.energy_tool import format_summary, report_dict
    several = len(scenario.actuators) > 1
    sections, documents, figures = [], {}, []
    for actuator in scenario.actuators:
        namespace = actuator.namespace
        data = read_joint_topics(bag, namespace)
        try:
            result = analyse(data)
        except ValueError as error:       # no dominant tone in the bag, say
            raise UsageError(f'{namespace}: the run is recorded in {bag}, but its energy '
                             f'cannot be analysed: {error} (vts energy {bag} --period S)'
                             ) from None
        lines = format_summary(result)
        if several:
            log(f'actuator {namespace} (from {actuator.initial_stiffness:g} N*m/rad):')
        for line in lines:
            log(line)
        name = f'run{namespace.replace("/", "_")}.png' if several else 'run.png'
        figure = plot_run(data, os.path.join(out, name),
                          f'vts demo: {scenario.name}' + (f' {namespace}' if several else ''))
        figures.append(figure)
        documents[namespace] = report_dict(result)
        sections.append((actuator, lines, figure))
    with open(os.path.join(out, 'energy.json'), 'w', encoding='utf-8') as stream:
        json.dump(documents if several else documents[scenario.namespaces[0]], stream,
                  indent=1, default=float)
    with open(os.path.join(out, 'report.md'), 'w', encoding='utf-8') as stream:
        stream.write('# vts demo\n\n')
        stream.write(f'Scenario `{scenario.name}`: {scenario.description} '
                     f'{scenario.duration:g} s, lock-step at {rate:g} Hz. Energies from the '
                     f"measured data of `bag/` (vts energy), true values from the simulator's "
                     f'ground truth.\n\n')
        for actuator, lines, figure in sections:
            stream.write(f'## {actuator.namespace}: initial stiffness '
                         f'{actuator.initial_stiffness:g} N*m/rad\n\n```\n')
            stream.write('\n'.join(lines))
            stream.write(f'\n```\n\n![run]({os.path.basename(figure)})\n\n')
        stream.write(f'Total time {time.monotonic() - started:.1f} s.\n')
    log(f'wrote {os.path.join(out, "report.md")}, {", ".join(figures)}, '
        f'{os.path.join(out, "energy.json")}')
    return 0
