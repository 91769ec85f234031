"""The benchmarks' ROS domains stay apart from the tests' (a shared domain mixes two graphs)."""

import os
import re
import sys

import pytest

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'bench')
sys.path.insert(0, BENCH)

from domains import bench_domain, FIRST, LAST, TESTS  # noqa: E402, I100
from ros_harness import next_domain_id  # noqa: E402


def test_no_test_draws_a_benchmark_domain():
    drawn = {next_domain_id() for _ in range(1000)}
    assert drawn <= set(TESTS) and not drawn & set(range(FIRST, LAST + 1))


def test_every_benchmark_takes_its_domain_from_the_benchmark_range():
    for name in sorted(os.listdir(BENCH)):
        if name.endswith('.py') and name != 'domains.py':
            with open(os.path.join(BENCH, name), encoding='utf-8') as stream:
                text = stream.read()
            fixed = re.findall(r"(?:DOMAIN\s*=\s*|'ROS_DOMAIN_ID',\s*str\()\s*(\d+)", text)
            assert not fixed, f'{name} sets a fixed ROS domain {fixed}: use bench_domain()'
    with pytest.raises(ValueError, match='leave 215..232'):
        bench_domain(16, 4)
