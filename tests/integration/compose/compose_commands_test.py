#!/usr/bin/env python3
"""Runs docker/docker-compose.yml's services as local processes.

Each service's exact command and environment from the compose file, with
the compose host names mapped to 127.0.0.1 (every SERVICE:PORT and the
0.0.0.0:PORT a service listens on become 127.0.0.1:<free port>), the
image's paths mapped to the build tree (/usr/local/bin -> BIN_DIR on PATH,
/usr/share/simcov/scenarios -> the source's scenarios/), and the postgres
service replaced by the throwaway database in $SIMCOV_TEST_DB, and a var/
of the test's own (SIMCOV_VAR_DIR, the containers' own filesystem) so that
nothing is started in or flushed from anyone else's. Services start in
depends_on order, each once its dependencies pass their own compose health
check (run as a local command too). Then the cli service's default command
runs one mission against them; it must complete, and it must be found
through the dashboard's JSON API with what the cli asked for.

  compose_commands_test.py COMPOSE_FILE BIN_DIR SOURCE_DIR LOG_DIR
"""
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import yaml

HEALTH_TIMEOUT_S = 60
MISSION_TIMEOUT_S = 240  # wall seconds; the default mission takes ~30 s


def fail(message):
    print(f"FAILED: {message}", file=sys.stderr)
    sys.exit(1)


def interpolate(value, env):
    """Compose's ${NAME}, ${NAME:-default}, ${NAME-default} and $$."""
    if not isinstance(value, str):
        return value

    def one(m):
        if m.group(0) == "$$":
            return "$"
        name, op, default = m.group(1), m.group(2), m.group(3) or ""
        if name in env and (env[name] != "" or op == "-"):
            return env[name]
        return default if op else ""

    return re.sub(r"\$\$|\$\{([A-Za-z_][A-Za-z0-9_]*)(?:(:?-)([^}]*))?\}", one, value)


def interpolate_all(node, env):
    if isinstance(node, dict):
        return {k: interpolate_all(v, env) for k, v in node.items()}
    if isinstance(node, list):
        return [interpolate_all(v, env) for v in node]
    return interpolate(node, env)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def env_dict(environment):
    if environment is None:
        return {}
    if isinstance(environment, list):
        return dict(item.split("=", 1) for item in environment)
    return {k: "" if v is None else str(v) for k, v in environment.items()}


def main():
    sys.stdout.reconfigure(line_buffering=True)
    compose_file, bin_dir, source_dir, log_dir = sys.argv[1:5]
    test_db = os.environ.get("SIMCOV_TEST_DB")
    if not test_db:
        fail("SIMCOV_TEST_DB must hold the test database's conninfo")
    os.makedirs(log_dir, exist_ok=True)
    var_dir = os.path.join(log_dir, "var")
    os.makedirs(var_dir, exist_ok=True)
    with open(compose_file) as f:
        compose = interpolate_all(yaml.safe_load(f), {})
    services = compose["services"]
    names = set(services)

    # Ports: every (service, container port) gets a free local port.
    ports = {}

    def local(service, port):
        key = (service, str(port))
        if key not in ports:
            ports[key] = free_port()
        return f"127.0.0.1:{ports[key]}"

    def rewrite(text, service):
        # One pass, so an address rewritten once is not rewritten again:
        # SERVICE:PORT is that service's port, 0.0.0.0:PORT and
        # 127.0.0.1:PORT are the port of the service being configured.
        text = re.sub(
            r"\b(" + "|".join(sorted(names)) + r"|0\.0\.0\.0|127\.0\.0\.1):(\d+)\b",
            lambda m: local(m.group(1) if m.group(1) in names else service, m.group(2)),
            text)
        return text.replace("/usr/share/simcov/scenarios",
                            os.path.join(source_dir, "scenarios"))

    def environment_of(name):
        env = dict(os.environ)
        env["PATH"] = bin_dir + os.pathsep + env.get("PATH", "")
        env["SIMCOV_VAR_DIR"] = var_dir
        for k, v in env_dict(services[name].get("environment")).items():
            if v.startswith(("postgresql://", "postgres://")) and "@postgres" in v:
                v = test_db  # the postgres service is the test database
            env[k] = rewrite(v, name)
        return env

    def command_of(name):
        command = services[name].get("command")
        if isinstance(command, str):
            command = ["sh", "-c", command]
        if not command:
            fail(f"service {name} has no command")
        return [rewrite(arg, name) for arg in command]

    def health_of(name):
        test = services[name].get("healthcheck", {}).get("test")
        if not test:
            fail(f"service {name} has no health check")
        if test[0] == "CMD-SHELL":
            return ["sh", "-c", rewrite(test[1], name)]
        if test[0] == "CMD":
            return [rewrite(arg, name) for arg in test[1:]]
        fail(f"service {name}: health check {test} is neither CMD nor CMD-SHELL")

    def depends(name):
        d = services[name].get("depends_on") or {}
        if isinstance(d, list):
            fail(f"service {name}: depends_on must say condition: service_healthy")
        for dep, spec in d.items():
            if spec.get("condition") != "service_healthy":
                fail(f"service {name}: depends_on {dep} is not service_healthy")
        return list(d)

    # Start order: dependencies first; postgres is the test database.
    started, order = {"postgres"}, []
    long_running = [n for n in services
                    if n != "postgres" and "cli" not in services[n].get("profiles", [])]
    while len(order) < len(long_running):
        ready = [n for n in long_running
                 if n not in order and all(d in started for d in depends(n))]
        if not ready:
            fail(f"depends_on has a cycle among {long_running}")
        for n in sorted(ready):
            order.append(n)
            started.add(n)

    procs = {}

    def stop_all():
        for name, p in reversed(list(procs.items())):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for name, p in procs.items():
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()

    try:
        for name in order:
            log = open(os.path.join(log_dir, f"{name}.log"), "w")
            print(f"starting {name}: {' '.join(command_of(name))}")
            procs[name] = subprocess.Popen(command_of(name), env=environment_of(name),
                                           stdout=log, stderr=subprocess.STDOUT)
            probe = health_of(name)
            deadline = time.time() + HEALTH_TIMEOUT_S
            while True:
                if procs[name].poll() is not None:
                    fail(f"{name} exited with {procs[name].returncode}; see {log.name}")
                r = subprocess.run(probe, env=environment_of(name),
                                   capture_output=True, text=True)
                if r.returncode == 0:
                    break
                if time.time() > deadline:
                    fail(f"{name} not healthy after {HEALTH_TIMEOUT_S} s: "
                         f"{' '.join(probe)}: {r.stdout}{r.stderr}")
                time.sleep(0.3)
            print(f"{name} healthy ({' '.join(probe)})")

        # One mission through the deployed services, as `docker compose run
        # --rm cli` would run it.
        cli = [n for n in services if "cli" in services[n].get("profiles", [])]
        if len(cli) != 1:
            fail(f"expected one service in the cli profile, found {cli}")
        for dep in depends(cli[0]):
            if dep != "postgres" and dep not in procs:
                fail(f"cli depends on {dep}, which is not running")
        print(f"running {cli[0]}: {' '.join(command_of(cli[0]))}")
        started = time.time()
        try:
            run = subprocess.run(command_of(cli[0]), env=environment_of(cli[0]),
                                 capture_output=True, text=True,
                                 timeout=MISSION_TIMEOUT_S)
        except subprocess.TimeoutExpired as e:
            fail(f"the mission did not end within {MISSION_TIMEOUT_S} s:\n"
                 f"{e.stdout or ''}\n{e.stderr or ''}")
        with open(os.path.join(log_dir, "cli.log"), "w") as f:
            f.write(run.stdout + run.stderr)
        if run.returncode != 0:
            fail(f"the mission failed ({run.returncode}):\n{run.stdout}\n{run.stderr}")
        print(run.stdout)
        print(f"mission ended after {time.time() - started:.0f} s: {run.stderr.strip()}")

        dashboard = [n for n in order if "simcov-dashboard" in " ".join(command_of(n))]
        if len(dashboard) != 1:
            fail("no dashboard service")
        # Where the dashboard listens: its health check's address.
        address = next(a for a in health_of(dashboard[0]) if re.match(r"127\.0\.0\.1:\d+$", a))
        with urllib.request.urlopen(f"http://{address}/api/missions") as r:
            listing = json.load(r)
        if listing["total"] != 1:
            fail(f"the dashboard lists {listing['total']} missions, expected 1: {listing}")
        mission = listing["missions"][0]
        cli_env = environment_of(cli[0])
        for key, env_name in (("drones", "SIMCOV_DRONES"), ("k", "SIMCOV_K")):
            if str(mission[key]) != cli_env[env_name]:
                fail(f"stored mission has {key} = {mission[key]}, "
                     f"the cli ran {env_name} = {cli_env[env_name]}")
        if mission["variant"] != cli_env["SIMCOV_VARIANT"]:
            fail(f"stored variant {mission['variant']}, ran {cli_env['SIMCOV_VARIANT']}")
        if str(mission["seed"]) != cli_env["SIMCOV_SEED"]:
            fail(f"stored seed {mission['seed']}, ran {cli_env['SIMCOV_SEED']}")
        with open(cli_env["SIMCOV_SCENARIO"]) as f:
            scenario = yaml.safe_load(f)["name"]
        if mission["scenario"] != scenario:
            fail(f"stored scenario {mission['scenario']}, ran {scenario} "
                 f"({cli_env['SIMCOV_SCENARIO']})")
        if mission["status"] != "completed" or not mission["completed"]:
            fail(f"the stored mission did not complete: status {mission['status']}")
        with urllib.request.urlopen(f"http://{address}/api/missions/{mission['id']}") as r:
            detail = json.load(r)
        if detail["uid"] != mission["uid"]:
            fail(f"mission detail {detail['uid']} does not match the listing {mission['uid']}")
        drones = {s["drone_id"] for s in detail["trajectories"]}
        if len(drones) != mission["drones"]:
            fail(f"trajectories of {len(drones)} drones, expected {mission['drones']}")
        if not any(c["valid"] for c in detail["captures"]):
            fail("the completed mission has no valid capture")
        print(f"mission {mission['id']} ({mission['uid']}) found through the dashboard: "
              f"status {mission['status']}, mission time {mission['mission_time_s']:.1f} s")
    finally:
        stop_all()
    for name, p in procs.items():
        if p.returncode not in (0, -signal.SIGTERM):
            fail(f"{name} exited with {p.returncode} on SIGTERM")
    print("compose commands test passed")


if __name__ == "__main__":
    main()
