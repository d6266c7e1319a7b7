from setuptools import find_packages, setup

package_name = 'dsm_runtime'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        # `dsm` on PATH in a sourced colcon workspace (the hooks colcon.pkg names)
        ('share/' + package_name + '/hook', ['hook/dsm_path.dsv', 'hook/dsm_path.sh']),
    ],
    python_requires='>=3.10',
    install_requires=[
        'setuptools',
        'numpy>=1.26,<3',
        'PyYAML>=6.0,<7',
        'rosbags>=0.10.9,<0.12',
        'mcap>=1.2,<2',
        'zstandard>=0.22,<1',
        'lz4>=4,<5',
        'cyclonedds>=0.10.5,<12',
        'joblib>=1.3,<2',
    ],
    extras_require={'test': ['pytest>=8,<10', 'ruff>=0.5']},
    zip_safe=True,
    maintainer='DSM simulator maintainers',
    maintainer_email='dsm@example.org',
    description=(
        'rclpy-compatible runtime (in-process and Cyclone DDS transports), message classes, '
        'rosbag2 MCAP record and replay, process launcher and the dsm command.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'dsm = dsm_runtime.cli.command:run',
        ],
        'dsm.verbs': [
            'topic = dsm_runtime.cli.topic:TopicVerb',
            'bag = dsm_runtime.cli.bag:BagVerb',
            'exec = dsm_runtime.cli.launch:ExecVerb',
            'launch = dsm_runtime.cli.launch:LaunchVerb',
        ],
    },
)
