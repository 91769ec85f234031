"""ament_pep257 docstring conventions (as in ros2/examples)."""

import os

from ament_pep257.main import main
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    paths = [os.path.join(ROOT, p) for p in ('vts_control', 'vts_sim_node', 'bench')
             if os.path.exists(os.path.join(ROOT, p))]
    rc = main(argv=paths + ['test'])
    assert rc == 0, 'Found code style errors / warnings'
