"""Setup of the rki_mobile ament_python package."""
from glob import glob

from setuptools import find_packages, setup

package_name = 'rki_mobile'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['data/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml', 'README.md']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='rki developers',
    maintainer_email='rki@example.org',
    description='Mobile robot of rki: odometry, fusion, line map, topology, planners, coverage, navigation (lecture part 2).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'topology_node = rki_mobile.nodes.topology_node:main',
            'odometry_node = rki_mobile.nodes.odometry_node:main',
            'fusion_node = rki_mobile.nodes.fusion_node:main',
            'path_planner_node = rki_mobile.nodes.path_planner_node:main',
            'navigator_node = rki_mobile.nodes.navigator_node:main',
            'coverage_node = rki_mobile.nodes.coverage_node:main',
            'line_map_node = rki_mobile.nodes.line_map_node:main',
            'route_client_node = rki_mobile.nodes.route_client_node:main',
        ],
    },
)
