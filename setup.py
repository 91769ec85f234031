"""Build script of the ament_python package vts_control."""

from glob import glob
import os

from setuptools import find_packages, setup

PACKAGE = 'vts_control'


def _data_files():
    files = [
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
    ]
    for directory in sorted({os.path.dirname(p) for p in glob('config/**/*', recursive=True)
                             if os.path.isfile(p)}):
        files.append((f'share/{PACKAGE}/{directory}',
                      sorted(p for p in glob(f'{directory}/*') if os.path.isfile(p))))
    return files


setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'bench']),
    package_data={PACKAGE: ['nodes/fastdds_udp_user_data.xml']},
    data_files=_data_files(),
    install_requires=['setuptools', 'numpy', 'scipy', 'pyyaml', 'matplotlib', 'rosbags', 'mcap'],
    zip_safe=True,
    maintainer='vts_control developers',
    maintainer_email='vts-control@example.org',
    description='Online stiffness control of a variable torsion stiffness actuator.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'vts = vts_control.cli.main:main',
            'vts_sim_node = vts_sim_node.node:main',
            'hold_controller = vts_control.nodes.hold_controller:main',
            'link_controller = vts_control.nodes.link_controller:main',
            'tone_estimator = vts_control.nodes.tone_estimator:main',
            'stiffness_controller = vts_control.nodes.stiffness_controller:main',
            'vts_recorder = vts_control.nodes.recorder:main',
            'calibrator = vts_control.nodes.calibrator:main',
        ],
    },
)
