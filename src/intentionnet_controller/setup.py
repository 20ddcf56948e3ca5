from setuptools import find_packages, setup

PACKAGE = 'intentionnet_controller'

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
    description='DECISION and IntentionNet learned controllers: datasets, training, inference, node, replay.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': ['controller_node = intentionnet_controller.controller_node:main'],
        'intentionnet.commands': [
            'dataset = intentionnet_controller.commands:register_dataset',
            'train = intentionnet_controller.commands:register_train',
            'validate = intentionnet_controller.commands:register_validate',
            'export = intentionnet_controller.commands:register_export',
            'average = intentionnet_controller.commands:register_average',
            'replay = intentionnet_controller.replay:register',
            'play = intentionnet_controller.play:register',
        ],
    },
)
