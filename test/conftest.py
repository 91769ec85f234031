"""Suite-wide settings: DDS on loopback unless the user chose otherwise; fixed examples."""

import os
import sys

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from hypothesis import settings  # noqa: E402
import pytest  # noqa: E402

# property tests draw the same examples on every run (deterministic suite, no example DB)
settings.register_profile('vts', derandomize=True, database=None)
settings.load_profile('vts')


def _shared_memory_files():
    try:
        return {name for name in os.listdir('/dev/shm') if name.startswith('fastrtps')}
    except FileNotFoundError:
        return set()


@pytest.fixture
def ros():
    """Yield a started :class:`RosHarness`; tear it down and check nothing is left."""
    from ros_harness import RosHarness
    import threading
    before_threads = {t.ident for t in threading.enumerate()}
    before_shm = _shared_memory_files()
    harness = RosHarness()
    try:
        yield harness
    finally:
        harness.close()
    leftover = [t for t in threading.enumerate()
                if t.ident not in before_threads and t.is_alive() and not t.daemon]
    assert not leftover, f'threads left behind: {leftover}'
    new_files = _shared_memory_files() - before_shm
    assert not new_files, f'shared-memory files left behind: {sorted(new_files)}'
