"""The numerical core must import without rclpy, message packages or matplotlib."""

import os
import pkgutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FORBIDDEN = ('rclpy', 'matplotlib', 'std_msgs', 'sensor_msgs', 'rosidl_runtime_py')


def test_core_imports_without_ros_or_matplotlib():
    import vts_control.core as core
    modules = [f'vts_control.core.{m.name}' for m in pkgutil.iter_modules(core.__path__)]
    assert len(modules) >= 8
    code = (
        'import sys\n'
        f'for name in {modules!r}:\n'
        '    __import__(name)\n'
        f'bad = sorted(m for m in sys.modules if m.split(".")[0] in {FORBIDDEN!r})\n'
        'print(",".join(bad))\n')
    result = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                            text=True, check=True)
    assert result.stdout.strip() == '', f'core pulled in {result.stdout.strip()}'
