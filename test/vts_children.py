"""
``vts`` as a child process of a test: its environment, started, run to its end, read.

Every child runs this interpreter and this checkout (``PYTHONPATH``) in the test's
environment (``conftest.py`` keeps DDS on loopback); a test gives it its own
``ROS_DOMAIN_ID``.
"""

import os
import subprocess
import sys

#: the checkout under test, first on a child's path
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VTS = (sys.executable, '-m', 'vts_control.cli.main')
#: UDP on loopback only: a child this test SIGKILLs leaves no shared memory behind
UDP_PROFILE = os.path.join(ROOT, 'test', 'udp_loopback_profile.xml')


def vts_env(domain_id=None, udp_only=False):
    """
    Return the environment of a ``vts`` child: this one, the checkout on its path.

    ``domain_id``: its ``ROS_DOMAIN_ID`` (None: inherited); ``udp_only``: with
    :data:`UDP_PROFILE` as its Fast DDS profile.
    """
    env = {**os.environ, 'PYTHONPATH': ROOT}
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    if udp_only:
        env['FASTRTPS_DEFAULT_PROFILES_FILE'] = UDP_PROFILE
    return env


def vts_child(*args, env, stderr=subprocess.STDOUT):
    """Start ``vts ARGS`` (this interpreter) in ``env``; its output (and errors) as text lines."""
    return subprocess.Popen([*VTS, *args], env=env, stdout=subprocess.PIPE, stderr=stderr,
                            text=True)


def vts_run(*args, env=None, timeout=120.0, cwd=ROOT, **popen):
    """
    Run ``vts ARGS`` to its end (``env`` None: :func:`vts_env`); return the finished run.

    ``popen``: more arguments of :func:`subprocess.run` (a ``preexec_fn``).
    """
    return subprocess.run([*VTS, *args], env=env or vts_env(), cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, check=False, **popen)


def read_until(stream, needle, lines, most=None):
    """
    Read lines of ``stream`` (a child's output) into ``lines`` until one holds ``needle``.

    Returns that line, or None at the end of the stream or after ``most`` lines (None: no
    limit).
    """
    for count, line in enumerate(stream, 1):
        lines.append(line)
        if needle in line:
            return line
        if most is not None and count >= most:
            return None
    return None


def clean_shared_memory():
    """Remove the Fast DDS shared-memory files of dead processes (``fastdds shm clean``)."""
    subprocess.run([os.path.join(os.path.dirname(sys.executable), 'fastdds'), 'shm', 'clean'],
                   capture_output=True, timeout=60.0, check=False)


def open_handles(pid, path):
    """Return how many file descriptors of process ``pid`` point at ``path``."""
    fds = f'/proc/{pid}/fd'
    return sum(os.path.realpath(os.path.join(fds, fd)) == str(path) for fd in os.listdir(fds))


def vts_beside(executor, node, domain_id, *args):
    """
    Run ``vts ARGS`` on ``domain_id`` while ``executor`` spins; return (status, out, err).

    ``node``: one of the executor's, whose timer looks at the child while it spins.
    """
    from rclpy.task import Future
    from vts_control.nodes.runner import spin_until
    child = vts_child(*args, env=vts_env(domain_id), stderr=subprocess.PIPE)
    done = Future()
    timer = node.create_timer(0.05, lambda: child.poll() is not None and not done.done()
                              and done.set_result(True))
    try:
        assert spin_until(executor, done, 60.0)
    finally:
        node.destroy_timer(timer)
        if child.poll() is None:            # the wait failed: end the tool this test started
            child.kill()
    out, err = child.communicate(timeout=10.0)
    return child.returncode, out, err
