"""``vts bag recover BAG``: turn a bag whose writer was killed back into a valid bag."""

from vts_control.cli.common import print_json


def add_parser(subparsers):
    """Register ``vts bag`` with its ``recover`` verb."""
    parser = subparsers.add_parser('bag', help='bag maintenance (recover a cut bag)')
    verbs = parser.add_subparsers(dest='verb', metavar='VERB')
    verbs.required = True
    recover = verbs.add_parser(
        'recover', help='salvage every complete chunk of a bag whose writer was killed',
        description='Copy every message of every complete MCAP chunk of BAG into a new, '
                    'valid bag (BAG_recovered by default) with a metadata.yaml.')
    recover.add_argument('bag')
    recover.add_argument('--out', default=None, help='new bag directory (BAG_recovered)')
    recover.add_argument('--json', action='store_true')
    parser.set_defaults(run=run)
    return parser


def run(args):
    """Recover and say how many messages were salvaged."""
    from vts_control.bag.recover import recover
    output, counts, problems = recover(args.bag, args.out)
    if args.json:
        print_json({'output': str(output), 'counts': counts, 'notes': problems})
    else:
        total = sum(counts.values())
        print(f'recovered {total} messages on {len(counts)} topics into {output}')
        for topic, count in sorted(counts.items()):
            print(f'  {topic}: {count}')
        for note in problems:
            print(f'  note: {note}')
    return 0
