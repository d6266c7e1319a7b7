from setuptools import find_packages, setup

package_name = 'dsm_example_controller'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    python_requires='>=3.10',
    install_requires=['setuptools'],
    extras_require={'test': ['pytest>=8,<10']},
    zip_safe=True,
    maintainer='DSM simulator maintainers',
    maintainer_email='dsm@example.org',
    description="A user's track speed-ratio controller in plain rclpy, for the DSM mission.",
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ratio_pd = dsm_example_controller.ratio_pd:main',
        ],
    },
)
