from setuptools import find_packages, setup

PACKAGE = 'intentionnet_localiser'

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
    description='GPS/odometry localiser with mode switching and Exit re-anchoring.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': ['localiser_node = intentionnet_localiser.localiser_node:main'],
        'intentionnet.commands': ['localise = intentionnet_localiser.localise_command:register'],
    },
)
