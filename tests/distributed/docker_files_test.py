#!/usr/bin/env python3
"""docker/: the container and cluster files parse and agree with each other and the server.

What would otherwise only show on a real cluster: a probe on a path the server does not
serve, a grace period shorter than the drain, a balancer limit below the server's, a tile
job whose tile count or file names its stitch does not match, a user the image lacks.

Usage: docker_files_test.py SOURCE_DIR TESSERA_SERVER
"""

import os
import re
import subprocess
import sys

import yaml

SOURCE, SERVER = sys.argv[1], sys.argv[2]
DOCKER = os.path.join(SOURCE, "docker")
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
    return condition


def load(name):
    with open(os.path.join(DOCKER, name)) as f:
        return list(yaml.safe_load_all(f))


SERVER_HELP = subprocess.run([SERVER, "--help"], capture_output=True, text=True,
                             check=True).stdout


def server_default(flag):
    """The default of a tessera-server flag, as its --help states it."""
    line = next(line for line in SERVER_HELP.splitlines() if line.lstrip().startswith(flag + " "))
    return int(re.search(r"\(default (\d+)", line).group(1))


dockerfile = open(os.path.join(DOCKER, "Dockerfile")).read()
nginx = open(os.path.join(DOCKER, "nginx.conf")).read()
image_user = re.search(r"^USER (\d+)", dockerfile, re.M).group(1)
image_port = re.search(r"TESSERA_PORT=(\d+)", dockerfile).group(1)
check("useradd" in dockerfile and f"--uid {image_user}" in dockerfile,
      f"Dockerfile: USER {image_user} is not made by useradd")
stages = re.findall(r"^FROM \S+ AS (\w+)", dockerfile, re.M)
check(stages[-1] == "runtime", f"Dockerfile: the last (default) stage is {stages[-1]}, not runtime")

# nginx: the replicas of compose, the server's limits.
(compose,) = load("compose.yaml")
services = compose["services"]
replicas = sorted(name for name in services if name.startswith("server-"))
check(len(replicas) == 3, f"compose.yaml: {len(replicas)} server replicas, not 3")
for upstream in ("tessera_render", "tessera_scenes", "tessera_jobs"):
    found = re.search(r"upstream %s \{(.*?)\}" % upstream, nginx, re.S)
    if not check(found is not None, f"nginx.conf: no upstream {upstream}"):
        continue
    block = found.group(1)
    named = sorted(re.findall(r"server (\S+):(\d+) ", block))
    check([n for n, _ in named] == replicas,
          f"nginx.conf: upstream {upstream} names {named}, compose has {replicas}")
    check(all(p == image_port for _, p in named),
          f"nginx.conf: upstream {upstream} ports {named} are not the image's {image_port}")
    check(all(line.rstrip().endswith("# @replica") for line in block.splitlines()
              if line.strip().startswith("server ")),
          f"nginx.conf: upstream {upstream}: a server line without the # @replica marker")
body_mb = int(re.search(r"client_max_body_size (\d+)m;", nginx).group(1))
check(body_mb == server_default("--max-body-mb"),
      f"nginx.conf: client_max_body_size {body_mb}m, the server's --max-body-mb is "
      f"{server_default('--max-body-mb')}")
read_s = int(re.search(r"proxy_read_timeout (\d+)s;", nginx).group(1))
check(read_s > server_default("--render-timeout-s"),
      f"nginx.conf: proxy_read_timeout {read_s}s is not above --render-timeout-s")
render = re.search(r"location = /v1/render \{(.*?)\}", nginx, re.S).group(1)
check("non_idempotent" in render and "http_503" in render,
      "nginx.conf: /v1/render is not retried on the next replica")
# A kept scene's uploads and tiles meet on one replica: a consistent hash of its id, taken
# from the path of /v1/scenes/{id} and from a render's `scene` parameter.
scenes_upstream = re.search(r"upstream tessera_scenes \{(.*?)\}", nginx, re.S)
check(scenes_upstream is not None
      and re.search(r"hash \$scene_key consistent;", scenes_upstream.group(1)) is not None,
      "nginx.conf: tessera_scenes is not a consistent hash of the scene's id")
check(re.search(r"map \$arg_scene \$scene_key", nginx) is not None
      and re.search(r"~\^/v1/scenes/", nginx) is not None,
      "nginx.conf: $scene_key is not made of the render's `scene` and the /v1/scenes/ path")
check("proxy_pass http://$render_upstream;" in render,
      "nginx.conf: a tile of a kept scene does not go to the scene's replica")
scenes_location = re.search(r"location /v1/scenes \{(.*?)\}", nginx, re.S)
check(scenes_location is not None
      and "proxy_pass http://$render_upstream;" in scenes_location.group(1),
      "nginx.conf: uploads of scenes do not go to the scene's replica")
jobs = re.search(r"location /v1/jobs \{(.*?)\}", nginx, re.S).group(1)
check("non_idempotent" not in jobs, "nginx.conf: making a job must not be retried elsewhere")
check(services["nginx"]["depends_on"] == {r: {"condition": "service_healthy"} for r in replicas},
      "compose.yaml: nginx does not wait for every replica to be healthy")
for name in replicas:
    s = services[name]
    check(s["build"]["target"] == "runtime", f"compose.yaml: {name} is not the runtime image")
    check("/readyz" in " ".join(s["healthcheck"]["test"]), f"compose.yaml: {name}: no /readyz")
    grace = int(s["stop_grace_period"].rstrip("s"))
    check(grace > int(s["environment"]["TESSERA_DRAIN_TIMEOUT_S"]),
          f"compose.yaml: {name}: stop_grace_period {grace}s is not above the drain")
check(services["nginx"]["build"]["target"] in stages, "compose.yaml: nginx's target is no stage")

# Tokens and exposure (docs/http-api.md, "Tokens"): compose publishes on the loopback only, and
# every replica reads its tokens from a secret; nginx passes the client's Host (with its port,
# which the replicas compare a browser's Origin with) and leaves Authorization alone.
for port in services["nginx"]["ports"]:
    check(str(port).startswith("127.0.0.1:"),
          f"compose.yaml: nginx publishes {port} beyond this machine's loopback")
compose_secrets = compose.get("secrets", {})
for name in replicas:
    s = services[name]
    token_file = s["environment"].get("TESSERA_TOKEN_FILE", "")
    names = [x if isinstance(x, str) else x["source"] for x in s.get("secrets", [])]
    check(any(token_file == f"/run/secrets/{n}" and n in compose_secrets for n in names),
          f"compose.yaml: {name}: TESSERA_TOKEN_FILE {token_file!r} is no secret it mounts")
check(re.search(r"proxy_set_header Host \$http_host;", nginx) is not None,
      "nginx.conf: the Host sent on is not the client's $http_host")
check(re.search(r"proxy_set_header Authorization", nginx) is None
      and "proxy_pass_request_headers off" not in nginx,
      "nginx.conf: the Authorization header does not pass through")

# Kubernetes.
objects = {}
for name in sorted(os.listdir(os.path.join(DOCKER, "k8s"))):
    for doc in load(os.path.join("k8s", name)):
        objects[(doc["kind"], doc["metadata"]["name"])] = doc
deployment = objects[("Deployment", "tessera-server")]
pod = deployment["spec"]["template"]["spec"]
(container,) = pod["containers"]
env = {e["name"]: e["value"] for e in container["env"]}
check(container["readinessProbe"]["httpGet"]["path"] == "/readyz", "deployment: readiness")
check(container["livenessProbe"]["httpGet"]["path"] == "/healthz", "deployment: liveness")
check(pod["terminationGracePeriodSeconds"] > int(env["TESSERA_DRAIN_TIMEOUT_S"]),
      "deployment: terminationGracePeriodSeconds is not above the drain")
check(env["TESSERA_PORT"] == str(container["ports"][0]["containerPort"]),
      "deployment: TESSERA_PORT is not the container port")
check(str(pod["securityContext"]["runAsUser"]) == image_user,
      f"deployment: runAsUser is not the image's user {image_user}")
check(all(k in container["resources"].get(kind, {}) for kind in ("requests", "limits")
          for k in ("cpu", "memory")), "deployment: cpu and memory requests and limits")
token_file = env.get("TESSERA_TOKEN_FILE", "")
secret_volumes = {v["name"]: v["secret"]["secretName"] for v in pod["volumes"] if "secret" in v}
mounts = [m for m in container["volumeMounts"] if m["name"] in secret_volumes
          and token_file.startswith(m["mountPath"].rstrip("/") + "/")]
check(len(mounts) == 1 and mounts[0].get("readOnly"),
      f"deployment: TESSERA_TOKEN_FILE {token_file!r} is not in a read-only Secret volume")
check(str(env.get("TESSERA_HOST")) != "0.0.0.0" or token_file,
      "deployment: listens on every address without tokens")
service = objects[("Service", "tessera-server")]
check(service["spec"]["selector"] == deployment["spec"]["selector"]["matchLabels"],
      "service: its selector is not the deployment's labels")
check(service["spec"]["ports"][0]["targetPort"] in [p["name"] for p in container["ports"]],
      "service: targetPort is not a named port of the deployment")
# A client's uploads and tiles reach the pod that keeps its scene.
check(service["spec"].get("sessionAffinity") == "ClientIP",
      "service: no ClientIP affinity, so a client's tiles miss the pod its scene is on")
cache_mb = int(env.get("TESSERA_SCENE_CACHE_MB", "0"))
limit = container["resources"]["limits"]["memory"]
limit_mb = int(limit[:-2]) * (1024 if limit.endswith("Gi") else 1)
check(0 < cache_mb <= limit_mb // 2,
      f"deployment: TESSERA_SCENE_CACHE_MB {cache_mb} is not set within half the memory limit")

tiles_job = objects[("Job", "tessera-tiles")]
check(tiles_job["spec"]["completionMode"] == "Indexed", "tile job: not an Indexed Job")
n = tiles_job["spec"]["completions"]
tile_cmd = " ".join(tiles_job["spec"]["template"]["spec"]["containers"][0]["command"])
check(f"--tiles {n} " in tile_cmd, f"tile job: --tiles is not its {n} completions")
check('--index "$JOB_COMPLETION_INDEX"' in tile_cmd, "tile job: not indexed by the completion")
out = re.search(r'-o "([^"]+)"', tile_cmd).group(1).replace("$JOB_COMPLETION_INDEX", "*")
stitch_job = objects[("Job", "tessera-stitch")]
stitch_cmd = " ".join(stitch_job["spec"]["template"]["spec"]["containers"][0]["command"])
check(stitch_cmd.rstrip().endswith(out), f"stitch job: does not read the tiles {out}")
for job in (tiles_job, stitch_job):
    spec = job["spec"]["template"]["spec"]
    claims = [v["persistentVolumeClaim"]["claimName"] for v in spec["volumes"]
              if "persistentVolumeClaim" in v]
    check(all(("PersistentVolumeClaim", c) in objects for c in claims),
          f"{job['metadata']['name']}: claims {claims}, not all defined")
    check(str(spec["securityContext"]["runAsUser"]) == image_user,
          f"{job['metadata']['name']}: runAsUser is not the image's user")

if failures:
    print("\n".join("FAIL: " + f for f in failures), file=sys.stderr)
    sys.exit(1)
print(f"ok: Dockerfile, compose.yaml, nginx.conf and {len(objects)} Kubernetes objects agree")
