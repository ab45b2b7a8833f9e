"""A private single-node Slurm for tests: munged, slurmctld and slurmd started as plain child processes (no systemd,
no cgroups: proctrack/linuxproc, task/none) with every file in one temporary folder and free loopback ports picked
at start. stop() cancels what is still queued and stops exactly the three processes it started.

    cluster = SingleNodeSlurm(folder)
    cluster.start()          # raises SlurmUnavailable with the reason when it cannot start
    env = cluster.env()      # os.environ plus SLURM_CONF
    cluster.stop()
"""
import os
import pwd
import re
import shutil
import signal
import socket
import subprocess
import time

BINARIES = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol", "scancel", "sinfo")


class SlurmUnavailable(Exception):
    pass


def free_ports(n):
    socks = []
    try:
        for _ in range(n):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.bind(("127.0.0.1", 0))
            socks.append(s)
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def find_binary(name):
    return shutil.which(name) or next((p for p in (f"/usr/sbin/{name}", f"/usr/bin/{name}") if os.access(p, os.X_OK)),
                                      None)


def dead_scheduler_conf(path):
    """A slurm.conf whose controller port nobody listens on: the clients fail to reach it."""
    port = free_ports(1)[0]
    with open(path, "w", encoding="utf-8") as f:
        f.write(f"ClusterName=artvs-dead\nSlurmctldHost=localhost(127.0.0.1)\nSlurmctldPort={port}\n"
                f"AuthInfo=socket={os.path.dirname(path)}/no-munge.socket\n"
                "NodeName=localhost CPUs=1 State=UNKNOWN\nPartitionName=debug Nodes=localhost Default=YES\n")
    return path


class SingleNodeSlurm:
    def __init__(self, folder):
        self.dir = os.path.abspath(folder)
        self.conf = os.path.join(self.dir, "slurm.conf")
        self.procs = {}  # name -> Popen

    def env(self):
        e = dict(os.environ)
        e["SLURM_CONF"] = self.conf
        return e

    def run(self, *cmd, timeout=30):
        return subprocess.run(list(cmd), capture_output=True, text=True, timeout=timeout, env=self.env())

    def _spawn(self, name, cmd):
        log = open(os.path.join(self.dir, f"{name}.out"), "w", encoding="utf-8")
        self.procs[name] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                            env=self.env())
        log.close()

    def logs(self, lines=15):
        out = []
        for name in ("munged", "slurmctld", "slurmd"):
            path = os.path.join(self.dir, f"{name}.out")
            if os.path.exists(path):
                with open(path, encoding="utf-8", errors="replace") as f:
                    tail = f.read().splitlines()[-lines:]
                out.append(f"--- {name}:\n" + "\n".join(tail))
        return "\n".join(out)

    def _wait(self, what, ok, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for name, p in self.procs.items():
                if p.poll() is not None:
                    raise SlurmUnavailable(f"{name} exited with {p.returncode} while waiting for {what}\n{self.logs()}")
            if ok():
                return
            time.sleep(0.2)
        raise SlurmUnavailable(f"timed out after {timeout} s waiting for {what}\n{self.logs()}")

    def start(self, timeout=60):
        missing = [b for b in BINARIES if not find_binary(b)]
        if missing:
            raise SlurmUnavailable(f"{', '.join(missing)} not installed (Debian: slurm-wlm munge; "
                                   f"scripts/install-deps.sh installs them)")
        os.makedirs(os.path.join(self.dir, "state"), exist_ok=True)
        os.makedirs(os.path.join(self.dir, "spool"), exist_ok=True)
        key = os.path.join(self.dir, "munge.key")
        fd = os.open(key, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o400)
        with os.fdopen(fd, "wb") as f:
            f.write(os.urandom(1024))
        sock = os.path.join(self.dir, "munge.socket")
        try:
            self._spawn("munged", [find_binary("munged"), "--foreground", "--force", f"--socket={sock}",
                                   f"--key-file={key}", f"--pid-file={self.dir}/munged.pid",
                                   f"--log-file={self.dir}/munged.log", f"--seed-file={self.dir}/munged.seed"])
            self._wait("munged's socket", lambda: os.path.exists(sock), 15)
            # The node as slurmd sees it (CPUs, sockets, cores), so that it does not drain itself on a mismatch.
            probe = subprocess.run([find_binary("slurmd"), "-C"], capture_output=True, text=True, timeout=30)
            hw = re.search(r"CPUs=\S+ Boards=\S+ SocketsPerBoard=\S+ CoresPerSocket=\S+ ThreadsPerCore=\S+",
                           probe.stdout)
            if not hw:
                raise SlurmUnavailable(f"`slurmd -C` printed no node description: {probe.stdout}{probe.stderr}")
            self.cpus = int(re.search(r"CPUs=(\d+)", hw.group(0)).group(1))
            ctld_port, slurmd_port = free_ports(2)
            user = pwd.getpwuid(os.getuid()).pw_name  # root here and in CI
            with open(self.conf, "w", encoding="utf-8") as f:
                f.write(f"""# A private single-node Slurm (tests/scripts/single_node_slurm.py)
ClusterName=artvs-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser={user}
SlurmdUser={user}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={sock}
StateSaveLocation={self.dir}/state
SlurmdSpoolDir={self.dir}/spool
SlurmctldPidFile={self.dir}/slurmctld.pid
SlurmdPidFile={self.dir}/slurmd.pid
SlurmctldLogFile={self.dir}/slurmctld.log
SlurmdLogFile={self.dir}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
KillWait=5
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 {hw.group(0)} State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
""")
            self._spawn("slurmctld", [find_binary("slurmctld"), "-D", "-f", self.conf])
            self._spawn("slurmd", [find_binary("slurmd"), "-D", "-N", "localhost", "-f", self.conf])

            def idle():
                r = self.run("sinfo", "-h", "-N", "-o", "%T", timeout=15)
                return r.returncode == 0 and r.stdout.strip() in ("idle", "mixed", "allocated")

            self._wait("the node to come up (sinfo: idle)", idle, timeout)
        except BaseException:
            self.stop()
            raise

    def jobs(self):
        r = self.run("squeue", "-h", "-r", "-o", "%i %T")
        return [line.split() for line in r.stdout.splitlines() if line.strip()]

    def wait_idle(self, timeout):
        """Waits until the queue is empty; False on timeout."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if not self.jobs():
                return True
            time.sleep(0.5)
        return False

    def stop(self):
        """Cancels what is still queued (jobs of this private cluster only), then stops the daemons it started."""
        if self.procs.get("slurmctld") and self.procs["slurmctld"].poll() is None:
            try:
                self.run("scancel", "--user", str(os.getuid()), timeout=15)
                self.wait_idle(30)
            except (subprocess.TimeoutExpired, OSError):
                pass
        for name in ("slurmd", "slurmctld", "munged"):
            p = self.procs.pop(name, None)
            if p is None or p.poll() is not None:
                continue
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=10)
