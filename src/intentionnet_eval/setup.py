from setuptools import find_packages, setup

PACKAGE = 'intentionnet_eval'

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
    description='Metrics, classical baselines (PID, DWA) and the paper experiments.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': ['baseline_controller_node = intentionnet_eval.baseline_node:main'],
        'intentionnet.commands': [
            'generate = intentionnet_eval.imitation.generate_command:register',
            'dagger = intentionnet_eval.imitation.dagger_command:register',
            'evaluate-policy = intentionnet_eval.imitation.evaluate_command:register',
            'eval = intentionnet_eval.eval_command:register',
        ],
    },
)
