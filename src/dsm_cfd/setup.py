from setuptools import find_packages, setup

package_name = 'dsm_cfd'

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
        'numpy>=1.26,<3',
        'dsm_runtime',
        'dsm_sim',
        'dsm_bringup',
    ],
    extras_require={
        'test': ['pytest>=8,<10'],
    },
    zip_safe=True,
    maintainer='DSM simulator maintainers',
    maintainer_email='dsm@example.org',
    description=(
        'CFD pipeline (OpenFOAM v1912): the vehicle\'s resistance and yaw moment and the '
        'buoyancy modules\' drag as coefficient tables for the simulator, with a mesh study.'
    ),
    license='Apache-2.0',
    entry_points={
        'dsm.verbs': [
            'cfd = dsm_cfd.verb:CfdVerb',
        ],
    },
)
