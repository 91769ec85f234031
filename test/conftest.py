"""Suite-wide settings: DDS on loopback unless the user chose otherwise; fixed examples."""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from hypothesis import settings  # noqa: E402
import pytest  # noqa: E402
from vts_control.nodes.transport import ensure_localhost_discovery  # noqa: E402

ensure_localhost_discovery()

# property tests draw the same examples on every run (deterministic suite, no example DB)
settings.register_profile('vts', derandomize=True, database=None)
settings.load_profile('vts')


def _shared_memory_maps():
    """
    Return the Fast DDS shared-memory files this process maps (not other processes').

    A segment whose file is gone (``(deleted)``: its owner exited and it was removed) leaves
    nothing behind; Fast DDS may unmap it a little later, so it does not count.
    """
    with open('/proc/self/maps', encoding='utf-8') as maps:
        return {line.split()[5] for line in maps
                if '/dev/shm/fastrtps' in line and not line.rstrip().endswith('(deleted)')}


@pytest.fixture
def ros():
    """Yield a started :class:`RosHarness`; tear it down and check nothing is left."""
    from ros_harness import RosHarness
    import threading
    before_threads = {t.ident for t in threading.enumerate()}
    before_shm = _shared_memory_maps()
    with RosHarness() as harness:
        yield harness
    leftover = [t for t in threading.enumerate()
                if t.ident not in before_threads and t.is_alive() and not t.daemon]
    assert not leftover, f'threads left behind: {leftover}'
    new_maps = _shared_memory_maps() - before_shm
    assert not new_maps, f'shared-memory segments still mapped: {sorted(new_maps)}'
