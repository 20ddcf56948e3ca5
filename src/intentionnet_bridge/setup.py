from setuptools import find_packages, setup

PACKAGE = 'intentionnet_bridge'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/scenarios', ['scenarios/demo_campus.yaml']),
    ],
    install_requires=['setuptools', 'mujoco', 'numpy', 'scipy', 'shapely', 'PyYAML'],
    zip_safe=False,
    maintainer='IntentionNet maintainers',
    maintainer_email='maintainers@intentionnet.dev',
    description='Robot side: MuJoCo simulation of the Spot and the real Spot backend.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': ['bridge_node = intentionnet_bridge.bridge_node:main'],
                  'intentionnet.commands': ['sim-view = intentionnet_bridge.sim_view_command:register']},
)
