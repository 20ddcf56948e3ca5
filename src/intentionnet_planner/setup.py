from setuptools import find_packages, setup

PACKAGE = 'intentionnet_planner'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='IntentionNet maintainers',
    maintainer_email='maintainers@intentionnet.dev',
    description='Map-lite hierarchical planner: site bundles, A*, DLM/LPE intentions, planner node.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'console_scripts': ['planner_node = intentionnet_planner.planner_node:main'],
                  'intentionnet.commands': [
        'map = intentionnet_planner.map_command:register',
        'plan = intentionnet_planner.plan_command:register',
    ]},
)
