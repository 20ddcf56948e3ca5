"""`intentionnet test`: lint, colcon test of every package, the system tests, one summary line."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path


@dataclass
class Tally:
    """Counts from JUnit reports and from steps that are not tests (lint)."""

    passed: int = 0
    failed: int = 0
    skipped: int = 0

    def add_junit(self, report: Path) -> None:
        """Add the test cases of one JUnit XML file."""
        root = ET.parse(report).getroot()
        suites = [root] if root.tag == 'testsuite' else root.findall('testsuite')
        for suite in suites:
            total = int(suite.get('tests', 0))
            failed = int(suite.get('failures', 0)) + int(suite.get('errors', 0))
            skipped = int(suite.get('skipped', 0))
            self.failed += failed
            self.skipped += skipped
            self.passed += total - failed - skipped


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `test` subcommand."""
    parser = subparsers.add_parser(
        'test', help='run ruff, every package test (colcon test) and the system tests',
        description='Lint with ruff, run colcon test on every package, then the system tests in test/. '
                    'Ends with "N passed, N failed"; exits non-zero on any failure.')
    parser.add_argument('--packages-select', nargs='+', metavar='PKG', help='only test these packages')
    parser.add_argument('--no-system', action='store_true', help='skip the system tests in test/')
    parser.add_argument('-k', metavar='EXPR', help='pytest -k expression for the system tests')
    parser.set_defaults(func=run)


def _step(title: str, command: list[str], cwd: Path) -> bool:
    """Run one step with its output streaming, say whether it passed."""
    print(f'\n==> {title}: {" ".join(command)}', flush=True)
    return subprocess.run(command, cwd=cwd).returncode == 0


def workspace_root() -> Path:
    """The repository root: set by the launcher, else the current directory."""
    return Path(os.environ.get('INTENTIONNET_ROOT', os.getcwd())).resolve()


def run(args: argparse.Namespace) -> int:
    """Run every step even after a failure, so one run shows everything that is wrong."""
    root = workspace_root()
    tally = Tally()
    ok = True
    lint_ok = _step('ruff', [sys.executable, '-m', 'ruff', 'check', 'src', 'test', 'benchmarks'], root)
    tally.passed += lint_ok
    tally.failed += not lint_ok
    select = ['--packages-select', *args.packages_select] if args.packages_select else []
    ok &= _step('colcon test', ['colcon', 'test', '--return-code-on-test-failure',
                                '--event-handlers', 'console_direct+', *select], root)
    ok &= _step('colcon test-result', ['colcon', 'test-result', '--verbose'], root)
    for report in sorted((root / 'build').glob('*/pytest.xml')):
        if not args.packages_select or report.parent.name in args.packages_select:
            tally.add_junit(report)
    if not args.no_system and (root / 'test').is_dir():
        report = root / 'log' / 'system_tests.xml'
        report.parent.mkdir(exist_ok=True)
        report.unlink(missing_ok=True)
        command = [sys.executable, '-m', 'pytest', 'test', '-p', 'no:cacheprovider', f'--junitxml={report}']
        if args.k:
            command += ['-k', args.k]
        ok &= _step('system tests', command, root) or _no_tests_collected(report)
        if report.exists():
            tally.add_junit(report)
    ok &= lint_ok and tally.failed == 0
    print(f'\n{tally.passed} passed, {tally.failed} failed, {tally.skipped} skipped')
    return 0 if ok else 1


def _no_tests_collected(report: Path) -> bool:
    """pytest exits 5 when a -k filter selects nothing; that is not a failure of the suite."""
    if not report.exists():
        return False
    root = ET.parse(report).getroot()
    suites = [root] if root.tag == 'testsuite' else root.findall('testsuite')
    return all(int(s.get('tests', 0)) == 0 and int(s.get('errors', 0)) == 0 for s in suites)
