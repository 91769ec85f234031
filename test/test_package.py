"""The ament_python package: a valid manifest, and a colcon build that ``ros2 run`` finds."""

import ast
import os
import shutil
import subprocess
import sys

from catkin_pkg.package import parse_package
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# module imported by the code -> the package.xml dependency that provides it
PROVIDERS = {'rclpy': 'rclpy', 'numpy': 'python3-numpy', 'scipy': 'python3-scipy',
             'yaml': 'python3-yaml', 'matplotlib': 'python3-matplotlib',
             'std_msgs': 'std_msgs', 'sensor_msgs': 'sensor_msgs',
             'diagnostic_msgs': 'diagnostic_msgs', 'rosgraph_msgs': 'rosgraph_msgs',
             'builtin_interfaces': 'builtin_interfaces', 'trajectory_msgs': 'trajectory_msgs',
             'std_srvs': 'std_srvs', 'rcl_interfaces': 'rcl_interfaces',
             'ament_index_python': 'ament_index_python', 'rosbags': 'python3-rosbags-pip',
             'mcap': 'python3-mcap-pip'}


def _imported_top_level_modules():
    found = set()
    for directory in ('vts_control', 'vts_sim_node'):
        for base, _, files in os.walk(os.path.join(ROOT, directory)):
            for name in files:
                if name.endswith('.py'):
                    with open(os.path.join(base, name), encoding='utf-8') as stream:
                        tree = ast.parse(stream.read())
                    for node in ast.walk(tree):
                        if isinstance(node, ast.Import):
                            found.update(alias.name.split('.')[0] for alias in node.names)
                        elif isinstance(node, ast.ImportFrom) and node.level == 0:
                            found.add(node.module.split('.')[0])
    return found


def test_manifest_is_format_3_and_lists_what_the_code_imports():
    package = parse_package(os.path.join(ROOT, 'package.xml'))
    assert package.package_format == 3 and package.name == 'vts_control'
    declared = {d.name for d in package.exec_depends}
    needed = {PROVIDERS[m] for m in _imported_top_level_modules() if m in PROVIDERS}
    assert needed - declared == set(), 'imported but not in package.xml'
    assert declared - needed == set(), 'declared in package.xml but never imported'


@pytest.mark.skipif(shutil.which('colcon', path=os.path.dirname(sys.executable)) is None
                    and shutil.which('colcon') is None, reason='colcon is not installed')
def test_colcon_build_installs_executables_that_ros2_run_finds(tmp_path):
    colcon = shutil.which('colcon', path=os.path.dirname(sys.executable)) or 'colcon'
    source = tmp_path / 'src' / 'vts_control'
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(
        '.venv', '.git', 'build', 'install', 'log', '__pycache__', '*.egg-info', 'demo_out'))
    result = subprocess.run(
        [colcon, 'build', '--base-paths', 'src', '--build-base', 'build',
         '--install-base', 'install', '--event-handlers', 'console_direct-'],
        cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    prefix = tmp_path / 'install' / 'vts_control'
    assert (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages'
            / 'vts_control').exists()
    assert (prefix / 'share' / 'vts_control' / 'package.xml').exists()
    assert (prefix / 'share' / 'vts_control' / 'config' / 'vts_params.yaml').exists()
    # Find the executable the way `ros2 run vts_control vts` does.
    code = ('from ament_index_python.packages import get_package_prefix\n'
            'import os\n'
            'print(os.path.join(get_package_prefix("vts_control"), "lib", "vts_control"))\n')
    env = {**os.environ, 'AMENT_PREFIX_PATH': str(prefix)}
    lookup = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                            text=True, check=True)
    executables = lookup.stdout.strip()
    path = os.path.join(executables, 'vts')
    assert os.access(path, os.X_OK), os.listdir(executables)
    site = next(str(p) for p in (prefix / 'lib').glob('python3*/site-packages'))
    run = subprocess.run([path, 'rod', '--points', '3', '--out', str(tmp_path / 'rod')],
                         env={**env, 'PYTHONPATH': site}, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    assert 'K_s' in run.stdout
