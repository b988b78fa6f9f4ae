#!/usr/bin/env python3
"""The operating rules of docker/Dockerfile and docker/compose.yaml, checked statically (no
container engine runs here). Prints one line per broken rule and exits 1 if any is broken.

    docker_rules.py DOCKERFILE COMPOSE_YAML CMAKELISTS
"""

import re
import shlex
import sys

import yaml

# Packages a runtime image must not hold: compilers, build tools, headers, test frameworks.
BUILD_ONLY = re.compile(r'(^|\b)(g\+\+|gcc|clang|cmake|ninja-build|make|[a-z0-9.+-]+-dev|'
                        r'libgtest|libgmock|googletest|libbenchmark|python3|protobuf-compiler)$')

# What each daemon image must run: its stage, gRPC port, the health service its check asks for.
DAEMONS = {'glean-server': ('50051', 'glean.v1.Planner'),
           'glean-sim': ('50052', 'glean.v1.Simulator')}
MODEL_DIR = '/srv/glean/model_repository'


def dockerfile_stages(text):
    """{stage name: (base, [(INSTRUCTION, arguments)])} with continuation lines joined."""
    text = re.sub(r'\\\n', ' ', text)
    stages, current = {}, None
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith('#'):
            continue
        instruction, _, rest = line.partition(' ')
        instruction = instruction.upper()
        if instruction == 'FROM':
            words = rest.split()
            current = words[2] if len(words) >= 3 and words[1].upper() == 'AS' else words[0]
            stages[current] = (words[0], [])
        elif current is not None:
            stages[current][1].append((instruction, rest.strip()))
    return stages


def chain(stages, name):
    """The instructions of a stage and of the stages it is built from, base first."""
    base, instructions = stages[name]
    return (chain(stages, base) if base in stages else []) + instructions


def exec_form(arguments):
    """The words of a JSON exec form (["a", "b"]) or of a shell form."""
    arguments = arguments.strip()
    if arguments.startswith('['):
        return yaml.safe_load(arguments)
    return shlex.split(arguments)


def check_dockerfile(text, cmakelists, errors):
    stages = dockerfile_stages(text)
    for name in ('build', 'runtime') + tuple(DAEMONS):
        if name not in stages:
            errors.append('Dockerfile: no stage %r' % name)
            return
    # The build stage configures without tests, with an option the project really has.
    configure = ' '.join(a for i, a in stages['build'][1] if i == 'RUN' and 'cmake -S' in a)
    match = re.search(r'-D(GLEAN_BUILD_TESTS)=OFF', configure)
    if not match:
        errors.append('Dockerfile: the build stage does not configure with -DGLEAN_BUILD_TESTS=OFF')
    elif not re.search(r'option\(%s\b' % match.group(1), cmakelists):
        errors.append('Dockerfile: CMakeLists.txt has no option %s' % match.group(1))
    # The runtime stage installs no build-only package.
    for instruction, arguments in stages['runtime'][1]:
        if instruction == 'RUN' and 'apt-get install' in arguments:
            install = arguments.split('apt-get install', 1)[1].split('&&')[0]
            for package in install.split():
                if not package.startswith('-') and BUILD_ONLY.search(package):
                    errors.append('Dockerfile: runtime installs build-only package %r' % package)
    for name, (port, service) in DAEMONS.items():
        instructions = chain(stages, name)
        users = [a for i, a in instructions if i == 'USER']
        if not users:
            errors.append('Dockerfile: %s runs as root (no USER)' % name)
        elif not re.fullmatch(r'[1-9][0-9]*(:[1-9][0-9]*)?', users[-1]):
            errors.append('Dockerfile: %s: USER %r is not a numeric non-root uid'
                          % (name, users[-1]))
        for instruction, arguments in stages[name][1] + stages['runtime'][1]:
            if instruction in ('COPY', 'ADD') and 'model_repository' in arguments:
                errors.append('Dockerfile: %s bakes the models in (%s %s)' % (name, instruction,
                                                                              arguments))
        health = [a for i, a in stages[name][1] if i == 'HEALTHCHECK']
        expected = ['glean', 'health', '127.0.0.1:' + port, '--service', service]
        if not health or 'CMD' not in health[0]:
            errors.append('Dockerfile: %s has no HEALTHCHECK' % name)
        elif exec_form(health[0].split('CMD', 1)[1])[:5] != expected:
            errors.append('Dockerfile: %s HEALTHCHECK is not "%s ..."' % (name, ' '.join(expected)))
        entrypoint = [exec_form(a) for i, a in stages[name][1] if i == 'ENTRYPOINT']
        if not entrypoint or '--port=' + port not in entrypoint[-1]:
            errors.append('Dockerfile: %s ENTRYPOINT does not listen on --port=%s' % (name, port))
        if name == 'glean-server' and entrypoint and \
                '--model_repository=' + MODEL_DIR not in entrypoint[-1]:
            errors.append('Dockerfile: glean-server does not read --model_repository=' + MODEL_DIR)


def check_compose(text, errors):
    compose = yaml.safe_load(text)
    services = compose.get('services', {})
    for name in DAEMONS:
        service = services.get(name)
        if service is None:
            errors.append('compose.yaml: no service %r' % name)
            continue
        command = service.get('command', [])
        for flag in ('--host=0.0.0.0', '--insecure'):
            if flag not in command:
                errors.append('compose.yaml: %s command lacks %s' % (name, flag))
    server = services.get('glean-server', {})
    mounts = [v for v in server.get('volumes', []) if isinstance(v, str)]
    wanted = '../model_repository:%s:ro' % MODEL_DIR
    if wanted not in mounts:
        errors.append('compose.yaml: glean-server does not mount %s' % wanted)
    # The plaintext daemons are fine only on the private network: the file must say so.
    if not re.search(r'private compose network', text):
        errors.append('compose.yaml: no comment says the plaintext daemons stay on the private '
                      'compose network')


def main(argv):
    dockerfile, compose, cmakelists = (open(path).read() for path in argv[1:4])
    errors = []
    check_dockerfile(dockerfile, cmakelists, errors)
    check_compose(compose, errors)
    for error in errors:
        print(error)
    if not errors:
        print('docker rules: Dockerfile and compose.yaml keep every rule')
    return 1 if errors else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
