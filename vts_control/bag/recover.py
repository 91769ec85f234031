"""
Recover a bag whose writer was killed: salvage every complete MCAP chunk into a new bag.

After a kill -9 the MCAP file has no summary or footer, so neither rosbags nor the seeking
mcap reader opens it; ``mcap.reader.NonSeekingReader(validate_crcs=False)`` still walks the
file record by record. Every message of every complete chunk is copied, bytes unchanged, into
a new rosbag2 directory (MCAP + metadata.yaml) next to the broken one.
"""

import os
from pathlib import Path

from mcap.reader import NonSeekingReader
from vts_control.bag.errors import BagError
from vts_control.bag.writer import BagWriter


def recover(path, output=None):
    """Salvage ``path`` (a bag directory or .mcap file) into ``output``; return the counts."""
    path = Path(os.fspath(path))
    if not path.exists():
        raise BagError(f'{path}: no such bag')
    # a split bag holds finished parts at the top and the open one in NAME_i/
    files = sorted(path.glob('**/*.mcap')) if path.is_dir() else [path]
    if not files:
        raise BagError(f'{path}: no .mcap file to recover')
    output = Path(output) if output else path.with_name(path.stem + '_recovered')
    writer = BagWriter(output)
    problems = []
    try:
        for file in files:
            with open(file, 'rb') as stream:
                reader = NonSeekingReader(stream, validate_crcs=False)
                try:
                    for schema, channel, message in reader.iter_messages(log_time_order=False):
                        if schema is None:
                            continue
                        writer.add_topic(channel.topic, schema.name)
                        writer.write(channel.topic, message.log_time, message.data)
                except Exception as error:  # the truncated tail: stop at the last record
                    problems.append(f'{file.name}: stopped at a cut record '
                                    f'({type(error).__name__})')
    finally:
        writer.close()
    return output, dict(writer.counts), problems
