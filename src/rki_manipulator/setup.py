"""Setup of the rki_manipulator ament_python package."""
from glob import glob

from setuptools import find_packages, setup

package_name = 'rki_manipulator'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['robots/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml', 'README.md']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='rki developers',
    maintainer_email='rki@example.org',
    description='Industrial manipulator of rki: DH kinematics, inverse kinematics, dynamics, trajectories, axis control (lecture part 3).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ik_node = rki_manipulator.nodes.ik_node:main',
            'trajectory_node = rki_manipulator.nodes.trajectory_node:main',
            'axis_control_node = rki_manipulator.nodes.axis_control_node:main',
            'safety_node = rki_manipulator.nodes.safety_node:main',
        ],
    },
)
