#!/usr/bin/env python3
"""The Grafana dashboard against the real daemons: after one plan and one episode every metric
that a panel's expression names is in glean-server's or glean-sim's /metrics, and every
expression parses in promtool (as a recording rule)."""

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
import urllib.request

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..')
sys.path.insert(0, os.path.join(ROOT, 'python', 'tests'))
import daemons  # noqa: E402

ARGS = None

# What may stand in a PromQL expression beside metric names (the functions, aggregations and
# keywords the dashboard uses, and more that a panel might reasonably use).
PROMQL_WORDS = {
    'sum', 'min', 'max', 'avg', 'count', 'topk', 'bottomk', 'quantile', 'by', 'without', 'on',
    'ignoring', 'group_left', 'group_right', 'and', 'or', 'unless', 'offset', 'bool',
    'rate', 'irate', 'increase', 'delta', 'idelta', 'histogram_quantile', 'clamp_min',
    'clamp_max', 'abs', 'round', 'time', 'vector', 'scalar', 'label_replace', 'avg_over_time',
    'max_over_time', 'min_over_time', 'sum_over_time', 'absent', 'resets', 'changes'}


def dashboard_expressions(path):
    """{(panel title, refId): expr} of every target of every panel."""
    with open(path) as f:
        dashboard = json.load(f)
    out = {}
    for panel in dashboard['panels']:
        for target in panel.get('targets', []):
            out[(panel['title'], target['refId'])] = target['expr']
    return out


def as_promql(expr):
    """The expression as Grafana sends it: its range variable replaced by a duration."""
    return expr.replace('$__rate_interval', '5m')


def metric_names(expr):
    """The metric names an expression reads: what is left once label matchers, grouping
    clauses, ranges, numbers and PromQL's own words are taken out."""
    text = re.sub(r'"[^"]*"', '', as_promql(expr))
    text = re.sub(r'\{[^}]*\}', '', text)
    text = re.sub(r'\b(by|without|on|ignoring)\s*\([^)]*\)', '', text)
    text = re.sub(r'\[[^\]]*\]', '', text)
    words = set(re.findall(r'[A-Za-z_:][A-Za-z0-9_:]*', text))
    return words - PROMQL_WORDS


def exported_names(url):
    """Every sample name (histograms' _bucket, _sum and _count included) a /metrics serves."""
    from prometheus_client.parser import text_string_to_metric_families
    with urllib.request.urlopen(url, timeout=30) as response:
        text = response.read().decode()
    return {s.name for family in text_string_to_metric_families(text) for s in family.samples}


class DashboardTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix='dashboard_test_')
        subprocess.run([sys.executable, os.path.join(ROOT, 'python', 'generate_stubs.py'),
                        '--proto_dir', os.path.join(ROOT, 'proto'), '--out', cls.work],
                       check=True, stdout=subprocess.DEVNULL)
        sys.path[:0] = [cls.work, os.path.join(ROOT, 'python')]
        from glean_client import Planner, Scene, Simulator
        cls.server = daemons.planner(ARGS.server, {'branching': ARGS.model})
        cls.sim = daemons.simulator(ARGS.sim)
        # One plan and one episode, so that the labelled series (by model, by outcome) exist.
        with Planner(cls.server.grpc_target) as planner:
            planner.plan('branching', [0.5, 0.05], [0.2, 0.8], iterations=20, candidates=4)
        blocks, discs, task, frames = daemons.arm_demonstration(ARGS.data)
        with Simulator(cls.sim.grpc_target) as simulator:
            simulator.execute_plan(Scene(blocks, discs, task), frames)
        cls.exported = exported_names(cls.server.metrics_url) | exported_names(cls.sim.metrics_url)
        cls.expressions = dashboard_expressions(ARGS.dashboard)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.sim.stop()
        shutil.rmtree(cls.work, ignore_errors=True)

    def test_the_name_extraction_sees_every_metric(self):
        self.assertEqual(metric_names(
            'histogram_quantile(0.9, sum by (le, model) (rate(glean_a_bucket{x="y"}[5m])))'
            ' / on (instance) group_left up'), {'glean_a_bucket', 'up'})

    def test_every_metric_a_panel_reads_is_exported(self):
        self.assertGreater(len(self.expressions), 20)
        used = set()
        for (title, ref), expr in self.expressions.items():
            names = metric_names(expr)
            self.assertTrue(names, '%s/%s reads no metric: %s' % (title, ref, expr))
            missing = names - self.exported
            self.assertFalse(missing, '%s/%s: %s not exported; expr: %s'
                             % (title, ref, sorted(missing), expr))
            used |= names
        # Every glean family of both daemons is on the dashboard, but build info and the
        # demonstrations counter (GenerateDemonstrations, not serving) and those of Control and
        # stepped episodes that exist only once one has run.
        families = {re.sub(r'_(bucket|sum|count)$', '', n) for n in self.exported
                    if n.startswith('glean_')}
        shown = {re.sub(r'_(bucket|sum|count)$', '', n) for n in used}
        self.assertEqual(families - shown, {'glean_build_info', 'glean_sim_build_info',
                                            'glean_sim_demonstrations_total'})

    def test_every_expression_parses_in_promtool(self):
        rules = os.path.join(self.work, 'dashboard_rules.yml')
        with open(rules, 'w') as f:
            f.write('groups:\n  - name: dashboard\n    rules:\n')
            for i, expr in enumerate(self.expressions.values()):
                f.write('      - record: glean:dashboard:expr%d\n        expr: %s\n'
                        % (i, json.dumps(as_promql(expr))))
        check = subprocess.run(['promtool', 'check', 'rules', rules], capture_output=True,
                               text=True)
        self.assertEqual(check.returncode, 0, check.stdout + check.stderr)
        self.assertIn('SUCCESS: %d rules found' % len(self.expressions), check.stdout)


if __name__ == '__main__':
    daemons.run_tests(globals(), '--dashboard')
