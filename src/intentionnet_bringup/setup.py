from setuptools import find_packages, setup

PACKAGE = 'intentionnet_bringup'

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
    description='Orchestrator, command-line tool and run recording for the IntentionNet stack.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'intentionnet = intentionnet_bringup.cli:main',
            'bag_recorder = intentionnet_bringup.recorder_node:main',
            'cmd_vel_mux = intentionnet_bringup.cmd_vel_mux_node:main',
        ],
        'intentionnet.commands': [
            'test = intentionnet_bringup.test_command:register',
            'teleop = intentionnet_bringup.teleop_command:register',
            'bench = intentionnet_bringup.bench_command:register',
            'demo = intentionnet_bringup.demo_command:register_demo',
            'navigate = intentionnet_bringup.demo_command:register_navigate',
        ],
    },
)
