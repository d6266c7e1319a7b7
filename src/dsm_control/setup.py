from setuptools import find_packages, setup

package_name = 'dsm_control'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    python_requires='>=3.10',
    install_requires=[
        'setuptools',
        'numpy>=1.26,<3', 'scipy>=1.11,<2', 'dsm_runtime',
    ],
    extras_require={'test': [
        'pytest>=8,<10', 'scikit-fuzzy>=0.5,<0.6', 'networkx>=3,<4', 'PyYAML>=6,<7',
    ]},
    zip_safe=True,
    maintainer='DSM simulator maintainers',
    maintainer_email='dsm@example.org',
    description=(
        'Fuzzy inference engine, key-hole path, fuzzy speed controller, fuzzy-adaptive PID '
        'speed-ratio controller and vessel-follow planner, and their nodes.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'path_tracker = dsm_control.nodes.path_tracker:main',
            'speed_controller = dsm_control.nodes.speed_controller:main',
            'ratio_controller = dsm_control.nodes.ratio_controller:main',
            'vessel_planner = dsm_control.nodes.vessel_planner:main',
        ],
    },
)
