"""Setup of the rki_sim_bridge ament_python package."""
from glob import glob

from setuptools import find_packages, setup

package_name = 'rki_sim_bridge'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['worlds/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml', 'README.md']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='rki developers',
    maintainer_email='rki@example.org',
    description='Simulators for the rki robots, the node launcher, bag tools and data importers.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'rki_launch = rki_sim_bridge.launcher:main',
            'rki_carmen_import = rki_sim_bridge.carmen_import:main',
            'rki_bag_plot = rki_sim_bridge.bag_plot:main',
            'mobile_sim_node = rki_sim_bridge.nodes.mobile_sim_node:main',
            'arm_sim_node = rki_sim_bridge.nodes.arm_sim_node:main',
            'bag_recorder_node = rki_sim_bridge.nodes.bag_recorder_node:main',
            'bag_player_node = rki_sim_bridge.nodes.bag_player_node:main',
            'tour_driver_node = rki_sim_bridge.nodes.tour_driver_node:main',
            'mobile_demo_node = rki_sim_bridge.nodes.mobile_demo_node:main',
            'arm_demo_node = rki_sim_bridge.nodes.arm_demo_node:main',
            'coverage_demo_node = rki_sim_bridge.nodes.coverage_demo_node:main',
            'foxglove_bridge_node = rki_sim_bridge.nodes.foxglove_bridge_node:main',
            'cell_sim_node = rki_sim_bridge.nodes.cell_sim_node:main',
        ],
    },
)
