"""docker/nginx.conf run on loopback in front of given servers: for tests/distributed's
nginx test and bench/scaling.py.

The configuration is the file itself with the lines marked `# @replica` replaced by the
servers, the `# @listen` port, the `# @user`, and the /var/lib/nginx/ and /var/log/nginx/
paths moved into a temporary folder."""

import grp
import os
import pwd
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import urllib.request

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TEMPLATE = os.path.join(SOURCE, "docker", "nginx.conf")


class ConfigError(Exception):
    pass


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def nginx_config(workdir, ports, port):
    """docker/nginx.conf with these replicas' ports, its own port, user and folders."""
    # As root, nginx switches its workers to this user: the one who owns the folder.
    user = "user {} {};".format(pwd.getpwuid(os.geteuid()).pw_name,
                                grp.getgrgid(os.getegid()).gr_name)
    lines = []
    for line in open(TEMPLATE).read().splitlines():
        if line.rstrip().endswith("# @replica"):
            indent = line[:len(line) - len(line.lstrip())]
            if "server-1:" in line:  # one marked line stands for the whole list
                settings = line.split(":8080", 1)[1].split(";", 1)[0]
                lines += [f"{indent}server 127.0.0.1:{p}{settings};" for p in ports]
            continue
        if line.rstrip().endswith("# @listen"):
            line = re.sub(r"listen \d+;", f"listen 127.0.0.1:{port};", line)
        if line.rstrip().endswith("# @user"):
            line = user
        lines.append(line.replace("/var/lib/nginx/", workdir + "/")
                     .replace("/var/log/nginx/", workdir + "/"))
    directives = "\n".join(line.split("#", 1)[0] for line in lines)
    for marker in ("server-1:", "/var/lib/nginx", "/var/log/nginx", "listen 8080"):
        if marker in directives:
            raise ConfigError(f"docker/nginx.conf changed: {marker!r} left after generating "
                              "the test's config")
    return "\n".join(lines) + "\n"


def find_nginx():
    return os.environ.get("NGINX") or shutil.which("nginx") or (
        "/usr/sbin/nginx" if os.path.exists("/usr/sbin/nginx") else None)


class Balancer:
    """nginx in front of the servers on these ports, until stop(); `url` is its address and
    `error_log` the path of its error log."""

    def __init__(self, ports, nginx=None):
        nginx = nginx or find_nginx()
        if not nginx:
            raise ConfigError("nginx is not installed (scripts/install-deps.sh installs "
                              "nginx-light)")
        self.workdir = tempfile.mkdtemp(prefix="tessera-nginx-")
        os.chmod(self.workdir, 0o755)
        port = free_port()
        conf = os.path.join(self.workdir, "nginx.conf")
        with open(conf, "w") as f:
            f.write(nginx_config(self.workdir, ports, port))
        self.error_log = os.path.join(self.workdir, "error.log")
        self.process = subprocess.Popen(
            [nginx, "-p", self.workdir, "-c", conf, "-e", self.error_log,
             "-g", f"pid {self.workdir}/nginx.pid; daemon off;"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        self.url = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 30
        while not self.ready():
            if time.monotonic() > deadline:
                self.stop()
                raise ConfigError("nginx did not answer /readyz within 30 s")
            time.sleep(0.05)

    def ready(self):
        if self.process.poll() is not None:
            raise ConfigError(f"nginx exited {self.process.returncode}: "
                              f"{self.process.stderr.read()}")
        try:
            with urllib.request.urlopen(self.url + "/readyz", timeout=1) as r:
                return r.status == 200
        except OSError:
            return False

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGQUIT)
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
        shutil.rmtree(self.workdir, ignore_errors=True)
