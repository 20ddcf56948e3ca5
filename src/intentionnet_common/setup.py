from setuptools import find_packages, setup

PACKAGE = 'intentionnet_common'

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
    description='Shared helpers: ROS parameter/status/geometry conversions and test isolation.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={'pytest11': ['intentionnet_ros_domain = intentionnet_common.pytest_plugin']},
)
