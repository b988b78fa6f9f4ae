#!/usr/bin/env python3
"""deploy/k8s checked offline. `kubectl kustomize` renders the base and the tls overlay (no API
server is needed for that; `kubectl apply/create --dry-run=client` would need one for discovery).
Every rendered object is then checked against the Kubernetes API types of Debian's
python3-kubernetes (unknown fields, wrong types, missing required fields) and against the
operating rules: probes, ports, selectors, scrape annotations, resources, non-root, read-only root
filesystem, the model volume, the Secret's files, and the image's own ports and user.
Each rule is also broken in a copy of the rendered objects, which must be refused."""

import argparse
import copy
import os
import subprocess
import sys
import unittest

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import docker_rules  # noqa: E402

ARGS = None
NAMESPACE = 'glean'
MODEL_DIR = '/srv/glean/model_repository'
# apiVersion and kind -> the python3-kubernetes model class.
KINDS = {('v1', 'Namespace'): 'V1Namespace', ('v1', 'Service'): 'V1Service',
         ('v1', 'PersistentVolumeClaim'): 'V1PersistentVolumeClaim',
         ('apps/v1', 'Deployment'): 'V1Deployment',
         ('policy/v1', 'PodDisruptionBudget'): 'V1PodDisruptionBudget',
         ('networking.k8s.io/v1', 'NetworkPolicy'): 'V1NetworkPolicy'}
PRIMITIVES = {'str': (str,), 'int': (int,), 'bool': (bool,), 'float': (int, float),
              'object': (object,), 'datetime': (str,), 'date': (str,)}


def render(directory):
    out = subprocess.run([ARGS.kubectl, 'kustomize', directory], capture_output=True, text=True,
                         env=dict(os.environ, KUBECONFIG=os.devnull))
    if out.returncode != 0:
        raise AssertionError('kubectl kustomize %s failed:\n%s' % (directory, out.stderr))
    return [d for d in yaml.safe_load_all(out.stdout) if d]


# --- The API types ---------------------------------------------------------------------------

def check_grpc_action(value, path, errors):
    """Probe.grpc is newer (1.24) than python3-kubernetes' types: {port: int, service: str}."""
    if not isinstance(value, dict) or not isinstance(value.get('port'), int) or \
            set(value) - {'port', 'service'} or not isinstance(value.get('service', ''), str):
        errors.append('%s: not a GRPCAction {port: int, service: str}: %r' % (path, value))


def check_type(value, type_name, path, errors):
    """Appends to errors where value does not have the python3-kubernetes type type_name."""
    import kubernetes.client as api
    if type_name.startswith('list['):
        if not isinstance(value, list):
            errors.append('%s: a list expected, got %r' % (path, value))
            return
        for i, item in enumerate(value):
            check_type(item, type_name[5:-1], '%s[%d]' % (path, i), errors)
    elif type_name.startswith('dict('):
        if not isinstance(value, dict):
            errors.append('%s: a map expected, got %r' % (path, value))
            return
        for key, item in value.items():
            check_type(item, type_name[5:-1].split(', ', 1)[1], '%s.%s' % (path, key), errors)
    elif type_name in PRIMITIVES:
        wrong_bool = isinstance(value, bool) and type_name in ('int', 'float')
        if not isinstance(value, PRIMITIVES[type_name]) or wrong_bool:
            errors.append('%s: %s expected, got %r' % (path, type_name, value))
    else:
        model = getattr(api, type_name)
        if not isinstance(value, dict):
            errors.append('%s: a %s object expected, got %r' % (path, type_name, value))
            return
        fields = {json_name: attr for attr, json_name in model.attribute_map.items()}
        for key, item in value.items():
            if type_name == 'V1Probe' and key == 'grpc':
                check_grpc_action(item, path + '.grpc', errors)
            elif key not in fields:
                errors.append('%s: unknown field %r of %s' % (path, key, type_name))
            elif item is not None:
                check_type(item, model.openapi_types[fields[key]], path + '.' + key, errors)


def schema_errors(doc):
    import kubernetes.client as api
    where = '%s/%s' % (doc.get('kind'), doc.get('metadata', {}).get('name'))
    type_name = KINDS.get((doc.get('apiVersion'), doc.get('kind')))
    if type_name is None:
        return ['%s: apiVersion %r kind %r is not one this check knows'
                % (where, doc.get('apiVersion'), doc.get('kind'))]
    errors = []
    check_type(doc, type_name, where, errors)
    # Required fields: the models refuse None for them when they are built.
    try:
        api.ApiClient()._ApiClient__deserialize(doc, type_name)
    except ValueError as error:
        errors.append('%s: %s' % (where, error))
    return errors


# --- The operating rules ---------------------------------------------------------------------

def image_facts(dockerfile):
    """{daemon: (grpc port, metrics port, uid)} from the image's entrypoints and user."""
    stages = docker_rules.dockerfile_stages(dockerfile)
    facts = {}
    for name in docker_rules.DAEMONS:
        instructions = docker_rules.chain(stages, name)
        entry = [docker_rules.exec_form(a) for i, a in instructions if i == 'ENTRYPOINT'][-1]
        flags = dict(w.split('=', 1) for w in entry if w.startswith('--') and '=' in w)
        user = [a for i, a in instructions if i == 'USER'][-1]
        facts[name] = (int(flags['--port']), int(flags['--metrics_address'].rsplit(':', 1)[1]),
                       int(user.split(':')[0]))
    return facts


def container_ports(container):
    ports = {}
    for p in container.get('ports', []):
        ports[p['containerPort']] = p['containerPort']
        if 'name' in p:
            ports[p['name']] = p['containerPort']
    return ports


def probe_errors(where, probe, kind, ports, grpc_port, service, tls):
    if not probe:
        return ['%s: no %s' % (where, kind)]
    handler = 'tcpSocket' if tls else 'grpc'
    others = {'grpc', 'tcpSocket', 'httpGet', 'exec'} - {handler}
    if handler not in probe or others & set(probe):
        return ['%s: %s is not a %s probe (the kubelet\'s gRPC probe is plaintext only: gRPC '
                'without TLS, TCP with it): %r' % (where, kind, handler, probe)]
    port = probe[handler].get('port')
    errors = []
    if ports.get(port) != grpc_port:
        errors.append('%s: %s port %r is not the container\'s gRPC port %d'
                      % (where, kind, port, grpc_port))
    if not tls and probe['grpc'].get('service') != service:
        errors.append('%s: %s asks for service %r, not %r'
                      % (where, kind, probe['grpc'].get('service'), service))
    return errors


def secret_file_errors(where, args, pod, container):
    """TLS, token and metrics password flags name files under a read-only mount of a Secret
    volume: without --insecure the daemons refuse a gRPC host beyond loopback unless TLS and tokens
    guard it, and the image's metrics address (0.0.0.0) unless a password does."""
    secret_volumes = {v['name'] for v in pod.get('volumes', []) if 'secret' in v}
    mounts = [m['mountPath'].rstrip('/') + '/' for m in container.get('volumeMounts', [])
              if m['name'] in secret_volumes and m.get('readOnly')]
    errors = []
    for flag in ('--tls_cert', '--tls_key', '--auth_token_file', '--metrics_auth_file'):
        values = [a.split('=', 1)[1] for a in args if a.startswith(flag + '=')]
        if not values:
            errors.append('%s: args lack %s' % (where, flag))
        elif not any(values[0].startswith(m) for m in mounts):
            errors.append('%s: %s=%s is not on a read-only Secret mount' % (where, flag, values[0]))
    if '--insecure' in args:
        errors.append('%s: --insecure beside TLS' % where)
    return errors


def deployment_errors(d, docs, facts, tls):
    name = d['metadata']['name']
    where = 'Deployment/' + name
    if name not in facts:
        return ['%s: not a glean daemon (%s)' % (where, ', '.join(facts))]
    grpc_port, metrics_port, uid = facts[name]
    service = docker_rules.DAEMONS[name][1]
    spec = d['spec']
    pod = spec['template']['spec']
    labels = spec['template']['metadata'].get('labels', {})
    annotations = spec['template']['metadata'].get('annotations', {})
    errors = []
    if not set(spec['selector'].get('matchLabels', {}).items()) <= set(labels.items()):
        errors.append('%s: selector %r does not match the pod labels %r'
                      % (where, spec['selector'], labels))
    if name == 'glean-server' and spec.get('replicas') != 2:
        errors.append('%s: replicas %r, not 2' % (where, spec.get('replicas')))
    containers = [c for c in pod['containers'] if c.get('name') == name]
    if not containers:
        return errors + ['%s: no container %r' % (where, name)]
    container = containers[0]
    ports = container_ports(container)
    for port in (grpc_port, metrics_port):
        if port not in ports.values():
            errors.append('%s: containerPort %d (the image\'s) is not declared' % (where, port))
    wanted = {'prometheus.io/scrape': 'true', 'prometheus.io/port': str(metrics_port),
              'prometheus.io/path': '/metrics'}
    for key, value in wanted.items():
        if annotations.get(key) != value:
            errors.append('%s: annotation %s is %r, not %r'
                          % (where, key, annotations.get(key), value))
    for kind in ('readinessProbe', 'livenessProbe'):
        errors += probe_errors(where, container.get(kind), kind, ports, grpc_port, service, tls)
    args = container.get('args', [])
    if '--host=0.0.0.0' not in args:
        errors.append('%s: args lack --host=0.0.0.0' % where)
    if tls:
        errors += secret_file_errors(where, args, pod, container)
    elif '--insecure' not in args:
        errors.append('%s: args lack --insecure (the plaintext base)' % where)
    resources = container.get('resources', {})
    for part in ('requests', 'limits'):
        for what in ('cpu', 'memory'):
            if what not in resources.get(part, {}):
                errors.append('%s: resources.%s.%s is not set' % (where, part, what))
    pod_security = pod.get('securityContext', {})
    if pod_security.get('runAsNonRoot') is not True:
        errors.append('%s: securityContext.runAsNonRoot is not true' % where)
    if pod_security.get('runAsUser') != uid:
        errors.append('%s: runAsUser %r is not the image\'s uid %d'
                      % (where, pod_security.get('runAsUser'), uid))
    security = container.get('securityContext', {})
    if security.get('readOnlyRootFilesystem') is not True:
        errors.append('%s: readOnlyRootFilesystem is not true' % where)
    if security.get('allowPrivilegeEscalation') is not False:
        errors.append('%s: allowPrivilegeEscalation is not false' % where)
    if name == 'glean-server':
        errors += model_volume_errors(where, pod, container, docs)
    errors += service_errors(name, labels, ports, grpc_port, docs)
    return errors


def model_volume_errors(where, pod, container, docs):
    claims = {o['metadata']['name'] for o in docs if o['kind'] == 'PersistentVolumeClaim'}
    mounts = [m for m in container.get('volumeMounts', []) if m['mountPath'] == MODEL_DIR]
    if not mounts or mounts[0].get('readOnly') is not True:
        return ['%s: no read-only volume mounted at %s' % (where, MODEL_DIR)]
    volume = [v for v in pod.get('volumes', []) if v['name'] == mounts[0]['name']]
    claim = volume[0].get('persistentVolumeClaim', {}).get('claimName') if volume else None
    if claim not in claims:
        return ['%s: the model volume is not a PersistentVolumeClaim of these manifests (%r)'
                % (where, claim)]
    return []


def service_errors(name, labels, ports, grpc_port, docs):
    services = [o for o in docs if o['kind'] == 'Service' and o['spec'].get('selector') and
                set(o['spec']['selector'].items()) <= set(labels.items())]
    if not services:
        return ['Deployment/%s: no Service selects its pods' % name]
    errors = []
    for s in services:
        where = 'Service/' + s['metadata']['name']
        if s['spec'].get('clusterIP') != 'None':
            errors.append('%s: not headless (clusterIP %r): clients cannot resolve every pod'
                          % (where, s['spec'].get('clusterIP')))
        targets = [ports.get(p.get('targetPort', p['port'])) for p in s['spec']['ports']]
        if grpc_port not in targets:
            errors.append('%s: no port targets the gRPC port %d' % (where, grpc_port))
    return errors


def manifest_errors(docs, facts, tls):
    errors = []
    for doc in docs:
        errors += schema_errors(doc)
        if doc['kind'] != 'Namespace' and doc['metadata'].get('namespace') != NAMESPACE:
            errors.append('%s/%s: namespace %r, not %r' % (doc['kind'], doc['metadata']['name'],
                                                           doc['metadata'].get('namespace'),
                                                           NAMESPACE))
    deployments = [d for d in docs if d['kind'] == 'Deployment']
    names = sorted(d['metadata']['name'] for d in deployments)
    if names != sorted(facts):
        errors.append('Deployments %r, not one per daemon %r' % (names, sorted(facts)))
    for d in deployments:
        errors += deployment_errors(d, docs, facts, tls)
    return errors


# --- The tests -------------------------------------------------------------------------------

def find(docs, kind, name):
    return [d for d in docs if d['kind'] == kind and d['metadata']['name'] == name][0]


def mount(container, name):
    return [m for m in container['volumeMounts'] if m['name'] == name][0]


def server_container(docs):
    return find(docs, 'Deployment', 'glean-server')['spec']['template']['spec']['containers'][0]


class ManifestsTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        with open(os.path.join(ARGS.root, 'docker', 'Dockerfile')) as f:
            cls.facts = image_facts(f.read())
        cls.base = render(os.path.join(ARGS.root, 'deploy', 'k8s'))
        cls.tls = render(os.path.join(ARGS.root, 'deploy', 'k8s', 'tls'))

    def test_the_image_facts(self):
        self.assertEqual(self.facts, {'glean-server': (50051, 9464, 10001),
                                      'glean-sim': (50052, 9465, 10001)})

    def test_base_keeps_every_rule(self):
        self.assertEqual(sorted((d['kind'], d['metadata']['name']) for d in self.base), [
            ('Deployment', 'glean-server'), ('Deployment', 'glean-sim'),
            ('Namespace', 'glean'), ('NetworkPolicy', 'glean-daemons'),
            ('PersistentVolumeClaim', 'glean-model-repository'),
            ('PodDisruptionBudget', 'glean-server'), ('Service', 'glean-server'),
            ('Service', 'glean-sim')])
        self.assertEqual(manifest_errors(self.base, self.facts, tls=False), [])

    def test_tls_overlay_keeps_every_rule(self):
        self.assertEqual(manifest_errors(self.tls, self.facts, tls=True), [])
        volumes = find(self.tls, 'Deployment', 'glean-server')['spec']['template']['spec'][
            'volumes']
        self.assertIn({'name': 'secrets', 'secret': {'secretName': 'glean-tls',
                                                     'defaultMode': 0o440}}, volumes)
        # With tokens the gRPC ports are open to every namespace.
        policy = find(self.tls, 'NetworkPolicy', 'glean-daemons')
        self.assertNotIn('from', policy['spec']['ingress'][0])

    def refused(self, docs, edit, message, tls=False):
        broken = copy.deepcopy(docs)
        edit(broken)
        errors = manifest_errors(broken, self.facts, tls)
        self.assertTrue(any(message in e for e in errors),
                        'expected %r among %r' % (message, errors))

    def test_schema_refuses_unknown_fields_wrong_types_and_missing_required(self):
        self.refused(self.base, lambda d: server_container(d).update(imagePullPolcy='Always'),
                     "unknown field 'imagePullPolcy' of V1Container")
        self.refused(self.base, lambda d: find(d, 'Deployment', 'glean-server')['spec'].update(
            replicas='2'), 'spec.replicas: int expected')
        self.refused(self.base, lambda d: server_container(d).pop('name'),
                     'Invalid value for `name`, must not be `None`')
        self.refused(self.base, lambda d: server_container(d)['readinessProbe']['grpc'].update(
            port='grpc'), 'not a GRPCAction')

    def test_rules_refuse_each_broken_rule(self):
        c = server_container
        self.refused(self.base, lambda d: c(d)['readinessProbe']['grpc'].update(port=50052),
                     "readinessProbe port 50052 is not the container's gRPC port 50051")
        self.refused(self.base, lambda d: c(d)['livenessProbe']['grpc'].update(
            service='glean.v1.Simulator'), "asks for service 'glean.v1.Simulator'")
        self.refused(self.base, lambda d: c(d).pop('livenessProbe'), 'no livenessProbe')
        self.refused(self.base, lambda d: find(d, 'Service', 'glean-server')['spec'].update(
            selector={'app.kubernetes.io/name': 'glean-srv'}), 'no Service selects its pods')
        self.refused(self.base, lambda d: find(d, 'Service', 'glean-sim')['spec'].pop(
            'clusterIP'), 'Service/glean-sim: not headless')
        self.refused(self.base, lambda d: find(d, 'Deployment', 'glean-sim')['spec']['template'][
            'metadata']['annotations'].pop('prometheus.io/port'),
            "annotation prometheus.io/port is None, not '9465'")
        self.refused(self.base, lambda d: c(d)['resources'].pop('limits'),
                     'resources.limits.cpu is not set')
        self.refused(self.base, lambda d: find(d, 'Deployment', 'glean-server')['spec'].update(
            replicas=1), 'replicas 1, not 2')
        self.refused(self.base, lambda d: find(d, 'Deployment', 'glean-server')['spec'][
            'template']['spec']['securityContext'].pop('runAsNonRoot'),
            'runAsNonRoot is not true')
        self.refused(self.base, lambda d: c(d)['securityContext'].update(
            readOnlyRootFilesystem=False), 'readOnlyRootFilesystem is not true')
        self.refused(self.base, lambda d: mount(c(d), 'model-repository').pop('readOnly'),
                     'no read-only volume mounted at ' + MODEL_DIR)
        self.refused(self.base, lambda d: c(d)['args'].remove('--host=0.0.0.0'),
                     'args lack --host=0.0.0.0')
        self.refused(self.base, lambda d: c(d)['ports'].pop(), 'containerPort 9464')
        self.refused(self.tls, lambda d: c(d)['args'].append('--insecure'),
                     '--insecure beside TLS', tls=True)
        self.refused(self.tls, lambda d: c(d)['args'].remove(
            '--metrics_auth_file=/etc/glean/secrets/metrics_auth'),
                     'args lack --metrics_auth_file', tls=True)
        self.refused(self.tls, lambda d: mount(c(d), 'secrets').pop('readOnly'),
                     'is not on a read-only Secret mount', tls=True)
        # A gRPC probe against a TLS port fails: the overlay must not keep one.
        self.refused(self.tls, lambda d: c(d)['readinessProbe'].update(
            grpc={'port': 50051, 'service': 'glean.v1.Planner'}),
            'readinessProbe is not a tcpSocket probe', tls=True)


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument('--root', default=os.path.join(HERE, '..'))
    parser.add_argument('--kubectl', default='kubectl')
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == '__main__':
    main()
